#pragma once
/// \file ear.h
/// EAR, edge-aware resampling (Huang, Wu, Gong, Cohen-Or, Ascher, Zhang: "Edge-aware point set
/// resampling", ACM TOG 32(1), 2013), run the way CGAL documents it: jet normals with a
/// consistent orientation, a few passes of CGAL::bilateral_smooth_point_set (the paper's
/// bilateral projection, Sec. 4), then CGAL::edge_aware_upsample_point_set (Sec. 5).
/// Defaults are those of CGAL's bilateral_smooth_point_set and edge_aware_upsample_point_set
/// examples; CGAL's absolute neighbour radius is expressed here in units of the spacing delta.

#include "baselines/normals.h"
#include "core/types.h"

#include <string>

namespace rfeps::baselines {

/// Parameters of ear_consolidate.
struct EarParams {
  /// Normals used by both CGAL steps; CGAL's EAR documentation estimates them with jets.
  NormalParams normals{NormalEstimator::Jet, 18, 18, true};
  /// Use the input cloud's normals instead of estimating them (throws when it has none).
  bool use_input_normals = false;
  /// Passes of bilateral smoothing (CGAL example: 3). 0 skips the smoothing.
  int smooth_iterations = 3;
  /// Neighbours of the bilateral projection (count; CGAL example: 120).
  int smooth_k = 120;
  /// Sharpness angle of the bilateral normal weight, degrees in [0, 90] (CGAL example: 25).
  double smooth_sharpness_angle = 25;
  /// Neighbour radius of the bilateral projection, in units of delta; 0 = k nearest only
  /// (CGAL's default).
  double smooth_radius = 0;
  /// Sharpness angle of the upsampling, degrees in [0, 90] (CGAL example: 25).
  double sharpness_angle = 25;
  /// Priority of insertions along sharp features, [0, 1] (CGAL example: 0).
  double edge_sensitivity = 0;
  /// Initial neighbour radius of the upsampling, in units of delta. CGAL replaces any radius
  /// below its own average spacing by 3 x that spacing, so 3 is CGAL's effective default.
  double neighbor_radius = 3;
  /// Output size = ratio x input size (CGAL example: 4). Must be > 1.
  double upsample_ratio = 4;
  /// Throws InvalidInputError (naming the field) on out-of-range values.
  void validate() const;
};

/// Output of ear_consolidate.
struct EarResult {
  PointCloud cloud;     ///< smoothed input points followed by the inserted ones, with normals
  double delta = 0;     ///< spacing of the input (paper footnote 1)
  double seconds = 0;   ///< wall time of the whole method (normals included)
};

/// EAR consolidation of `in` (#P by 3 positions; normals used only with use_input_normals).
/// Output labels are empty. Throws InvalidInputError when `in` is invalid, has fewer points than
/// the neighbourhoods need, lacks normals while use_input_normals is set, or params are bad.
EarResult ear_consolidate(const PointCloud& in, const EarParams& params = {});

}  // namespace rfeps::baselines
