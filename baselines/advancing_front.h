#pragma once
/// \file advancing_front.h
/// `gd`: greedy Delaunay-based surface reconstruction (Cohen-Steiner and Da, "A greedy Delaunay-
/// based surface reconstruction algorithm", The Visual Computer 20, 2004), which is CGAL's
/// Advancing_front_surface_reconstruction. The facets CGAL returns are re-oriented here: made
/// consistent across manifold edges, then each connected patch flipped to agree with the input
/// normals (area-weighted vote), so the output faces outward.

#include "core/types.h"

#include <cstddef>

namespace rfeps::baselines {

/// Parameters of advancing_front_reconstruct (CGAL's defaults; both are unitless).
struct AdvancingFrontParams {
  /// Candidate triangles whose radius ratio (circumradius / shortest edge) exceeds this bound are
  /// rejected when they would enlarge the surface (CGAL default 5).
  double radius_ratio_bound = 5;
  /// Maximal angle between the normals of adjacent facets, in radians (CGAL default 0.52,
  /// about 30 degrees).
  double beta = 0.52;
  /// Orient the facets outward (needs the input's normals). false: the facets as CGAL returns
  /// them, and no normals are needed: the failure gate's reference (app/gate.h) is scored by CD
  /// and F1 alone, which do not depend on the faces' orientation, and skips the PCA normals and
  /// their orientation (0.67 of its 2.25 s on the 50K block at 0.5%).
  bool orient = true;
  /// Throws InvalidInputError unless radius_ratio_bound > 0 and 0 < beta < pi.
  void validate() const;
};

/// Output of advancing_front_reconstruct.
struct AdvancingFrontResult {
  TriangleMesh mesh;                ///< vertices = the input points, faces oriented outward
  std::size_t patches = 0;          ///< orientation patches (edge-connected through manifold edges)
  std::size_t flipped_faces = 0;    ///< faces reversed relative to CGAL's output
  double seconds = 0;               ///< wall time
};

/// Reconstructs a surface interpolating `in.P`. Needs normals (for the outward orientation) unless
/// `params.orient` is false. Throws InvalidInputError when `in` is invalid, has no normals (with
/// orient) or fewer than 4 points, or params are bad.
AdvancingFrontResult advancing_front_reconstruct(const PointCloud& in,
                                                 const AdvancingFrontParams& params = {});

}  // namespace rfeps::baselines
