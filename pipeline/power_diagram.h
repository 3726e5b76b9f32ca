#pragma once
/// \file power_diagram.h
/// Step 7 of the paper (Sec. 3.4, `subsec:RPD_recon`): project every point onto the base surface,
/// build the power diagram of the projected points restricted to the base surface (edge points
/// weighted 8 delta^2, others 0; all zero = the restricted Voronoi diagram, "RVD"), and take its
/// dual triangulation, copied back onto the unprojected points.
///
/// Method (exact predicates throughout, CGAL Epick): the weighted Delaunay (regular) triangulation
/// of the projected points comes from CGAL::Regular_triangulation_3. A regular-triangulation facet
/// (a,b,c) is dual to a power-diagram edge (the segment between the power centres of its two
/// cells, or a ray for a convex-hull facet); it belongs to the restricted dual iff that edge meets
/// the base surface, which an AABB tree over the base triangles answers. Each kept triangle is
/// oriented so that its normal agrees with the base face normal at the intersection (outward).
/// Points whose weighted point is redundant (hidden) have no power cell and drop out.

#include "core/types.h"

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// Parameters of step 7.
struct PowerDiagramParams {
  /// Weight of edge points (label 2), in units of delta^2. Paper: 8 delta^2 (Sec. 3.4).
  /// 0 together with other_weight = 0 gives the restricted Voronoi diagram (paper's RVD ablation).
  double edge_weight = 8.0;
  /// Weight of all other points, in units of delta^2. Paper: 0 (the authors' code uses 1/9 of the
  /// edge weight).
  double other_weight = 0.0;
  /// Throws InvalidInputError naming the offending field.
  void validate() const;
};

/// Output of step 7 before repair.
struct RestrictedDual {
  /// Faces indexing the input points (rows of the P passed in), outward oriented.
  Faces F;
  Points projected;            ///< #P by 3 projections of the input points onto the base surface
  int hidden_points = 0;       ///< points without a vertex in the regular triangulation (redundant or duplicate)
  int dual_facets = 0;         ///< facets whose dual edge meets the base surface (= rows of F)
  int ray_facets = 0;          ///< of those, convex-hull facets (dual ray)
  int multi_hit_facets = 0;    ///< facets whose dual edge crosses the base surface more than once
  int unoriented_facets = 0;   ///< facets coplanar with the base normal (orientation by area vector)
  int triangulation_dimension = 3;  ///< dimension of the regular triangulation
  double seconds_projection = 0.0;     ///< wall time of the projection (AABB tree build + queries)
  double seconds_triangulation = 0.0;  ///< wall time of the regular triangulation
  double seconds_dual = 0.0;           ///< wall time of the restricted-dual extraction
};

/// Restricted power diagram dual of the points `P` on `base`.
/// \param P      #P by 3 positions.
/// \param labels empty or one PointLabel per point; label 2 (EdgePoint) gets edge_weight.
/// \param base   closed, outward-oriented base surface (step 6).
/// \param delta  point spacing (weights are multiples of delta^2).
/// \throws InvalidInputError on bad parameters, size mismatches, fewer than 4 points, an empty
///         base mesh, or when all projected points are coplanar (no 3D triangulation).
RestrictedDual restricted_power_dual(const Points& P, const std::vector<std::uint8_t>& labels,
                                     const TriangleMesh& base, double delta,
                                     const PowerDiagramParams& params);

}  // namespace rfeps::pipeline
