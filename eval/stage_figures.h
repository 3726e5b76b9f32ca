#pragma once
/// \file stage_figures.h
/// How far each stage of a run is from the ground truth (the reports' `stage_figures` object): the
/// point sets of steps 1-5 against the GT surface (mean squared exact distance, as OCD, and the
/// fraction of normals that oppose the nearest GT face), and the step-6 base surface against the
/// GT (both one-way mean squared distances). Lengths in the GT's unit-diagonal frame (METRICS.md).

#include "core/types.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace rfeps::eval {

class ClosestPointIndex;

/// The GT, normalized once, for several stage measurements.
class StageFigures {
 public:
  /// `gt`: the ground-truth mesh in the input frame. Throws InvalidInputError on an empty mesh.
  explicit StageFigures(const TriangleMesh& gt);
  ~StageFigures();
  StageFigures(const StageFigures&) = delete;
  StageFigures& operator=(const StageFigures&) = delete;

  /// {"points", "msd" (mean squared distance to the GT surface, = OCD), "rms", "p95" (95th
  /// percentile of the distance), and with `N` (#P by 3 unit normals) "flipped" (fraction with
  /// n . n_face < -0.5 for the nearest GT face)}. `P` in the input frame.
  nlohmann::json points(const Points& P, const Points* N = nullptr) const;

  /// {"cd" (sum of the two mean squared distances, exact closest points both ways from `n`
  /// area-uniform samples a side), "cd_gt_to_surface", "cd_surface_to_gt", "far_fraction" (of the
  /// surface's samples farther than `far` from the GT; `far` in the normalized frame)}.
  nlohmann::json surface(const TriangleMesh& S, std::size_t n = 50000, double far = 0.01) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfeps::eval
