#pragma once
/// \file metrics.h
/// Reconstruction and consolidation metrics, with the conventions of METRICS.md (the published
/// NMC / NDC evaluation code that the RFEPS paper cites, Sec. 6 "Evaluation metrics"):
/// - CD, F1, NC between a reconstructed mesh R and a GT mesh G from N area-uniform samples a side;
/// - ECD, EF1 on the edge samples (radius / |dot| rule) of both sides;
/// - OCD, OECD of a consolidated point set against the GT surface (paper Sec. 6: one-sided
///   Chamfer distance and its restriction to points within 0.005 of the GT feature lines);
/// - the GT-vs-GT ceiling (the GT against itself resampled with another seed).
/// Lengths are in the normalized frame (by default the GT bounding-box diagonal is 1).
/// The metric functions accept sample sets directly; evaluate() builds them from meshes.

#include "core/normalize.h"
#include "core/types.h"
#include "eval/mesh_health.h"
#include "gt/sampling.h"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rfeps {
class KdTree;
}

namespace rfeps::eval {

class ClosestPointIndex;

/// How the distance from a sample to "the other surface" is measured (METRICS.md, "Two distance
/// modes").
enum class DistanceMode {
  Samples,  ///< nearest sample of the other surface (the published convention, default)
  Surface,  ///< exact closest point on the other mesh (Embree); removes the target's sampling error
};
/// Parses "samples" / "surface"; throws InvalidInputError otherwise.
DistanceMode parse_distance_mode(const std::string& s);
std::string to_string(DistanceMode m);

/// Every convention of the evaluation. Defaults are those of METRICS.md / the paper.
struct EvalParams {
  /// Normalization fitted to the GT mesh and applied to every input (METRICS.md "Normalization":
  /// bounding-box diagonal 1, centre at the origin). All lengths below are in this frame.
  Normalization normalization = Normalization::UnitDiagonal;
  /// Area-uniform samples per surface (METRICS.md "Sampling": N = 100,000).
  std::size_t n_samples = 100000;
  /// Base seed: the GT samples use `seed`, the reconstruction's `seed + 1`, the ceiling's second
  /// GT sample set `seed + 2` (see the *_seed() accessors; all three are reported).
  std::uint64_t seed = 1;
  /// F1 distance threshold, strict (d < t). Normalized length (METRICS.md: 0.003).
  double f1_threshold = 0.003;
  /// Edge-sample rule: neighbours q with |p - q| <= edge_radius (normalized length, 0.004) ...
  double edge_radius = 0.004;
  /// ... and |n_p . n_q| < edge_max_abs_dot (dimensionless, 0.2) make p an edge sample.
  double edge_max_abs_dot = 0.2;
  /// EF1 distance threshold, strict. Normalized length (METRICS.md: 0.005).
  double ef1_threshold = 0.005;
  /// Distance mode of CD, F1 and NC (ECD / EF1 always compare the two edge-sample sets).
  DistanceMode mode = DistanceMode::Samples;
  /// OCD / OECD average squared distances (true, METRICS.md) or unsquared distances (false).
  bool ocd_squared = true;
  /// OECD keeps the points whose distance to the GT feature curves is < this (normalized length;
  /// paper Sec. 6: 0.005).
  double oecd_feature_distance = 0.005;
  /// Spacing of the resampled GT curve points used only as a k-d tree filter before the exact
  /// point-to-segment distance (normalized length; does not change the result).
  double curve_filter_spacing = 0.001;
  /// Compute the GT-vs-GT ceiling (METRICS.md "The ceiling").
  bool ceiling = true;
  /// Compute mesh health figures of the reconstruction.
  bool health = true;
  MeshHealthParams health_params;  ///< options of mesh_health()

  std::uint64_t gt_seed() const { return seed; }
  std::uint64_t reconstruction_seed() const { return seed + 1; }
  std::uint64_t ceiling_seed() const { return seed + 2; }

  /// Throws InvalidInputError naming the field when a value is out of range.
  void validate() const;
};

/// Nearest-sample pass S -> T: for every row of `from`, the unsquared distance to and the index
/// of its nearest point in `to` (OpenMP over rows). `to` must not be empty.
struct NearestResult {
  std::vector<double> distance;
  std::vector<int> index;
};
NearestResult nearest_samples(const Points& from, const KdTree& to);

/// Indices of the edge samples of one surface (METRICS.md "Edge samples"): p is one when some
/// sample q of the same set with |p - q| <= radius has |n_p . n_q| < max_abs_dot.
/// `P`, `N`: #S by 3 positions and unit normals. Ascending indices.
std::vector<int> edge_samples(const Points& P, const Points& N, double radius, double max_abs_dot);

/// Chamfer distance and F-score from two one-way distance lists (unsquared).
struct ChamferF1 {
  double cd = 0;          ///< mean(d_ab^2) + mean(d_ba^2)
  double cd_ab = 0;       ///< mean(d_ab^2): first set (GT) toward the second (reconstruction)
  double cd_ba = 0;       ///< mean(d_ba^2)
  double recall = 0;      ///< fraction of d_ab < threshold
  double precision = 0;   ///< fraction of d_ba < threshold
  double f1 = 0;          ///< 2PR/(P+R), 0 when P+R = 0
};
/// Throws InvalidInputError when a list is empty.
ChamferF1 chamfer_f1(const std::vector<double>& d_ab, const std::vector<double>& d_ba, double threshold);

/// ECD / EF1 between two edge-point sets, with the special cases of the published code.
struct EdgeMetrics {
  double ecd = 0, ecd_gt_to_rec = 0, ecd_rec_to_gt = 0;  ///< CD of the edge sets
  double ef1 = 0, precision = 0, recall = 0;             ///< F1 of the edge sets
  /// `gt_edges` is empty: ECD = 0, EF1 = 1 (and precision = recall = 1).
  bool no_gt_edge_samples = false;
  /// `rec_edges` is empty: it is replaced by one point at the origin.
  bool no_rec_edge_samples = false;
};
/// `gt_edges`, `rec_edges`: #E by 3 edge-sample positions (either may be empty).
EdgeMetrics edge_metrics(const Points& gt_edges, const Points& rec_edges, double ef1_threshold);

/// CD, F1, NC, ECD, EF1 of a reconstruction against a GT (all values raw, unscaled).
struct ReconstructionMetrics {
  DistanceMode mode = DistanceMode::Samples;
  double cd = 0, cd_gt_to_rec = 0, cd_rec_to_gt = 0;
  double f1 = 0, precision = 0, recall = 0;
  double nc = 0, nc_gt_to_rec = 0, nc_rec_to_gt = 0;
  double ecd = 0, ecd_gt_to_rec = 0, ecd_rec_to_gt = 0;
  double ef1 = 0, edge_precision = 0, edge_recall = 0;
  std::size_t n_samples_gt = 0, n_samples_rec = 0;
  std::size_t n_edge_samples_gt = 0, n_edge_samples_rec = 0;  ///< before the special cases
  /// Special case: the GT has no edge samples, so ECD = 0 and EF1 = 1 (published code).
  bool no_gt_edge_samples = false;
  /// Special case: the reconstruction has no edge samples; its edge set is the origin alone.
  bool no_rec_edge_samples = false;
};

/// Metrics between two sample sets (positions + unit normals; `face` is unused and may be empty).
/// `mode` Samples needs nothing else; Surface needs `gt_mesh` and `rec_mesh` (closest-point
/// indices over the meshes the samples came from, in the same frame). Throws InvalidInputError on
/// empty sets, missing normals, NaN, a missing index in Surface mode or invalid params.
ReconstructionMetrics compare_samples(const gt::SurfaceSamples& gt, const gt::SurfaceSamples& rec,
                                      const EvalParams& params, const ClosestPointIndex* gt_mesh = nullptr,
                                      const ClosestPointIndex* rec_mesh = nullptr);

/// Exact distance from each row of P to the nearest polyline of `curves`, for the rows where it is
/// < max_distance; +infinity elsewhere. A k-d tree over curve points resampled at `filter_spacing`
/// selects candidate segments; the distance itself is the exact point-to-segment distance.
/// Curves with one point count as points; empty curves are ignored.
std::vector<double> distances_to_curves(const Points& P, const FeatureCurves& curves, double max_distance,
                                        double filter_spacing);
/// Brute-force reference (all segments) for one point; +infinity when there are no curve points.
double distance_to_curves_brute_force(const Eigen::Vector3d& q, const FeatureCurves& curves);

/// OCD / OECD of a point set against the GT surface (paper Sec. 6).
struct ConsolidationMetrics {
  bool squared = true;                 ///< averages of squared (true) or plain distances
  double ocd = 0;                      ///< mean over all points of d(p, G)^2 (or d)
  std::size_t n_points = 0;
  bool features_given = false;         ///< OECD is computed only with GT feature curves
  std::optional<double> oecd;          ///< mean over the points within the feature distance; empty when none
  std::size_t n_oecd_points = 0;       ///< points within oecd_feature_distance of the curves
};
/// `P`: #P by 3 points; `gt_mesh`: index over the GT mesh; `curves`: GT feature curves or nullptr;
/// all in the same frame. Throws InvalidInputError on an empty or non-finite P.
ConsolidationMetrics consolidation_metrics(const Points& P, const ClosestPointIndex& gt_mesh,
                                           const FeatureCurves* curves, const EvalParams& params);

/// Inputs of a full evaluation, in their own (file) frame. `gt` is required.
struct EvalInputs {
  const TriangleMesh* gt = nullptr;              ///< ground-truth mesh
  const TriangleMesh* reconstruction = nullptr;  ///< reconstructed mesh (CD ... EF1, health)
  const Points* points = nullptr;                ///< consolidated point set (OCD, OECD)
  const FeatureCurves* gt_features = nullptr;    ///< GT feature curves (OECD)
};

/// Topology of the ground truth, for the failure gate (eval/failure_gate.h).
struct GtTopology {
  bool closed_manifold = false;   ///< closed, edge- and vertex-manifold, consistently oriented
  std::optional<long> genus;      ///< total genus when closed_manifold
  std::size_t components = 0;     ///< connected components (faces joined through edges)
  /// Components after merging those whose samples come closer than `merge_distance` to each
  /// other: a gap below the F1 threshold is one the evaluation counts as coincident surfaces, and
  /// no sampling of the surface at the evaluated density can show it either.
  std::size_t resolved_components = 0;
  double merge_distance = 0;      ///< = EvalParams::f1_threshold (normalized length)
};

/// GtTopology of `G` (already normalized) from its samples `gs` (with their faces).
GtTopology gt_topology(const TriangleMesh& G, const gt::SurfaceSamples& gs, double merge_distance);

struct EvalResult {
  EvalParams params;                                  ///< the conventions used
  Similarity transform;                               ///< the normalization (fitted to the GT)
  std::optional<ReconstructionMetrics> reconstruction;  ///< with a reconstruction
  std::optional<ReconstructionMetrics> ceiling;         ///< with params.ceiling
  std::optional<ConsolidationMetrics> consolidation;    ///< with points
  std::optional<MeshHealth> health;                     ///< with a reconstruction and params.health
  std::optional<GtTopology> gt_topology;                ///< with params.health
  std::vector<std::pair<std::string, double>> timings;  ///< wall seconds per stage
};

/// The full evaluation of METRICS.md: normalize by the GT, sample N points a side with the
/// recorded seeds, compute the metrics that apply, the ceiling and the mesh health.
/// Throws InvalidInputError (naming the input) on an empty / faceless / non-finite mesh or point
/// set, or on invalid params.
EvalResult evaluate(const EvalInputs& inputs, const EvalParams& params);

}  // namespace rfeps::eval
