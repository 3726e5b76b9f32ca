#pragma once
/// \file base_surface.h
/// Step 6 of the paper (Sec. 3.4, `subsec:RPD_recon`): the base surface, a watertight implicit
/// reconstruction of the augmented point set onto which every point is later projected.
/// The paper runs screened Poisson reconstruction; two library backends are available behind one
/// function. The libraries' headers are confined to base_surface.cpp / base_surface_cgal.cpp.

#include "core/types.h"

namespace rfeps::pipeline {

/// Which Poisson implementation computes the base surface.
enum class PoissonBackend {
  /// Kazhdan's screened Poisson (octree + marching cubes) as shipped in Open3D 0.16 (the paper's
  /// choice). Open3D fixes samples-per-node = 1.5 and point weight (screening) = 4 internally.
  Open3DScreened,
  /// CGAL's unscreened Poisson with Delaunay-refinement meshing
  /// (`poisson_surface_reconstruction_delaunay`, what the authors' code uses). Slower, coarser.
  CgalDelaunay,
};

/// Parameters of step 6.
struct BaseSurfaceParams {
  /// Implementation (paper: screened Poisson).
  PoissonBackend backend = PoissonBackend::Open3DScreened;
  /// Open3D: maximum octree depth (grid resolution 2^depth over the scaled bounding cube); 0 =
  /// automatic (our deviation, the default since commit 16229d4b, after rfeps-consolidation-11; the paper gives no
  /// depth). Depth 6 was chosen by measurement (50K points, 2 cores, median of 3): SPR takes 1.0 s
  /// at depth 6, 2.9 s at 7, 6.2 s at 8 (Open3D 0.16, mostly serial); the final mesh (whose
  /// vertices are the input points) is identical in quality on the clean cube/block/L-bracket at
  /// 6, 7, 8, and on raw 0.5%-noise input depth 6 needs no repair where 7 and 8 needed 25 and 535
  /// face changes (the finer surface follows the noise). But an indicator function cannot hold a
  /// wall or a slot thinner than about two cells: at depth 6 (cells of 2-3 delta at 50K points)
  /// the two sheets of a thin wall merge or tunnel, and the restricted dual inherits it (clean
  /// 50K: ABC cap abc8, walls 1.7 delta, genus 62 at depth 6, 1 = the GT's at 7; rotor genus 21 ->
  /// 4). The automatic depth starts at 6 and goes one level finer while more than 2% of the points
  /// lie on a wall or slot thinner than two cells (thin_feature_fraction) and the finer cells are
  /// still at least delta wide (finer cells than the sampling leave empty cells, and the
  /// surface breaks up: abc8 at depth 8, CD x1e4 1.24 against 0.11 at 7). Thick parts stay at 6
  /// and its cost.
  int depth = 0;
  /// Open3D: ratio between the reconstruction cube and the points' bounding cube (>= 1).
  double scale = 1.1;
  /// Open3D: linear interpolation of the implicit function at iso-surface extraction.
  bool linear_fit = false;
  /// Open3D: remove base-mesh vertices whose sampling density is below this quantile in [0,1)
  /// (0 = keep all). Trimming opens holes in the base surface; the restricted dual then has
  /// boundaries that the repair has to fill, so it is off by default.
  double density_trim_quantile = 0.0;
  /// Keep only the connected component of the base mesh with the largest area. Off by default:
  /// an input with several separate objects needs all of them (stray islands are removed by
  /// min_component_area_fraction instead).
  bool keep_largest_component = false;
  /// Remove base-mesh components whose area is below this fraction of the largest component's
  /// (stray islands that noisy inputs produce; points near them would otherwise be projected and
  /// connected there). 0 keeps all.
  double min_component_area_fraction = 0.01;
  /// CGAL: lower bound on the facet angles of the Delaunay-refined mesh (degrees).
  double cgal_angle_deg = 20.0;
  /// CGAL: upper bound on the Delaunay-ball radii, in units of delta.
  double cgal_radius = 30.0;
  /// CGAL: upper bound on the surface-approximation distance, in units of delta.
  double cgal_distance = 0.375;
  /// Worker threads for Open3D (0 = all). Open3D's parallel solver is not deterministic
  /// (measured: the surface changes from run to run with 2 threads); 1 thread is reproducible and,
  /// on 2 cores, hardly slower (Open3D's Poisson is mostly serial), hence the default.
  int threads = 1;
  /// Open3D: walls and slots thinner than this many cells of the octree depth used are widened to
  /// it for the indicator function (resolve_thin_features; our addition, the default since executor
  /// dual-repair-4; 0 = the paper's base surface of the points as they are). 3 cells: Open3D splats
  /// the normals with a degree-2 B-spline, whose support is 3 cells, so the normal fields of two
  /// sheets closer than that overlap; where the sampling does not support a finer depth, the
  /// indicator function then joins or tunnels them (clean rotor, a 2.7-delta shell with a
  /// 0.6-delta spot: genus 4 against the GT's 1, 2 with it; 2, 3 and 4 cells gave the same failures on
  /// the tuning half, docs/robustness.md).
  double thin_width = 3.0;

  /// Throws InvalidInputError naming the offending field.
  void validate() const;
};

/// Output of step 6.
struct BaseSurfaceResult {
  TriangleMesh mesh;             ///< closed (unless trimmed) triangle mesh, outward oriented
  int removed_components = 0;    ///< components dropped (keep_largest_component / min_component_area_fraction)
  int trimmed_vertices = 0;      ///< vertices removed by density trimming
  int depth = 0;                 ///< the octree depth used (Open3D backend)
  double thin_fraction = -1;     ///< automatic depth: thin_feature_fraction at the depth used (-1: fixed depth)
  int thin_moved = 0;            ///< thin_width: points moved along their normal for the indicator function
  bool flipped = false;          ///< the library's orientation was inward and was reversed
  double seconds = 0.0;          ///< wall time
};

/// Screened (or unscreened) Poisson reconstruction of an oriented point cloud.
/// \param cloud  #P by 3 positions with #P by 3 outward unit normals (required).
/// \param delta  the point spacing (used for the CGAL backend's length bounds).
/// \throws InvalidInputError on bad parameters, missing normals, fewer than 4 points or when the
///         library returns an empty surface.
BaseSurfaceResult base_surface(const PointCloud& cloud, const BaseSurfaceParams& params,
                               double delta);

/// The fraction of the points of an oriented cloud that lie on a wall or a slot thinner than
/// `width`: the points whose ball of radius `radius` holds a second sheet facing the opposite way
/// (at least a fifth of the ball's points with normals within 30 degrees of antiparallel, behind
/// the point for a wall, in front of it for a slot; single stray points with flipped normals are
/// no sheet) at a median distance along the normal below `width`. Every `stride`-th point is
/// tested (the fraction is a statistic of the whole cloud). Exposed for tests.
double thin_feature_fraction(const PointCloud& cloud, double width, double radius, int stride = 4);

/// The positions the indicator function is fitted to when BaseSurfaceParams::thin_width > 0: every
/// point of a wall or a slot thinner than `width` moves along its normal by half the missing
/// width, outward on a wall and away from the slot's opening on a slot, so that the two sheets lie
/// `width` apart. The second sheet is found as in thin_feature_fraction, within a ball of radius
/// `width` (at least a fifth of the ball's points face the other way, behind the point for a wall,
/// in front of it for a slot), at their median distance along the normal. The base surface only
/// restricts the power diagram of the unmoved points (step 7), so the output keeps their positions
/// and takes the topology of the widened surface. Returns the moved positions; `moved` (may be
/// null) counts the points moved.
Points resolve_thin_features(const PointCloud& cloud, double width, int* moved = nullptr);

namespace detail {
/// CGAL backend (base_surface_cgal.cpp). Returns a mesh with outward orientation.
TriangleMesh cgal_poisson(const PointCloud& cloud, const BaseSurfaceParams& params, double delta);
}  // namespace detail

}  // namespace rfeps::pipeline
