#pragma once
/// \file failure_gate.h
/// The failure gate of the reports (`rfeps report`'s "Failures" table, `rfeps run`'s verdict):
/// a reconstruction counts as catastrophic when it is farther from the ground truth than plain
/// interpolation of the same input (`none+gd`, greedy Delaunay on the raw points, the
/// raw-interpolation floor), or when its topology differs from a ground truth that the evaluation
/// resolves. A case fails when any of
///  - CD > kCdFloorFactor x CD(none+gd) and CD > kCdCeilingFactor x CD(GT vs GT);
///  - F1 < F1(none+gd) - kF1Margin;
///  - its genus or component count differs from the ground truth's, where the GT-vs-GT F1 is at
///    least kTopologyCeilingF1 (the GT is well sampled at N) and the GT is a closed 2-manifold.
/// GT components closer to each other than the F1 threshold count as one (GtTopology): a gap the
/// evaluation treats as a coincidence of surfaces is one no point sample can show either.

#include <optional>
#include <string>
#include <vector>

namespace rfeps::eval {

inline constexpr double kCdFloorFactor = 2.0;
inline constexpr double kCdCeilingFactor = 1.5;
inline constexpr double kF1Margin = 0.05;
inline constexpr double kTopologyCeilingF1 = 0.8;

/// What the gate reads of one case, its reference and its ground truth (raw metric values).
struct GateInput {
  double cd = 0, f1 = 0;                  ///< the case
  std::optional<long> genus;              ///< of the case's mesh (empty: not a closed oriented 2-manifold)
  std::optional<long> components;         ///< of the case's mesh
  std::optional<double> ref_cd, ref_f1;   ///< none+gd on the same input (empty: no reference)
  std::optional<double> ceiling_cd, ceiling_f1;  ///< GT vs GT
  std::optional<long> gt_genus;           ///< empty: the GT is not a closed 2-manifold
  std::optional<long> gt_components;      ///< resolved components (GtTopology)
};

struct GateVerdict {
  bool failed = false;
  /// Why, one entry per criterion that fired: "cd" (with the figures), "f1", "genus", "components".
  std::vector<std::string> reasons;
  /// Which criteria could be evaluated: cd and f1 need the reference, topology the ceiling and GT.
  bool cd_checked = false, f1_checked = false, topology_checked = false;
};

GateVerdict failure_gate(const GateInput& in);

}  // namespace rfeps::eval
