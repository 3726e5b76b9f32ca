// Step 6 (paper Sec. 3.4): screened Poisson base surface through Open3D; the CGAL backend is in
// base_surface_cgal.cpp. Open3D's headers stay in this file.
#include "pipeline/base_surface.h"

#include "core/errors.h"
#include "core/knn.h"
#include "core/log.h"
#include "core/spatial_order.h"
#include "core/stopwatch.h"
#include "pipeline/mesh_check.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <string>
#include <vector>

namespace rfeps::pipeline {

void BaseSurfaceParams::validate() const {
  auto fail = [](const std::string& m) { throw InvalidInputError("base surface parameters: " + m); };
  if (depth != 0 && (depth < 4 || depth > 12))
    fail("depth must be 0 (automatic) or in [4, 12], got " + std::to_string(depth));
  if (!(scale >= 1.0 && scale <= 4.0)) fail("scale must be in [1, 4], got " + std::to_string(scale));
  if (!(density_trim_quantile >= 0.0 && density_trim_quantile < 1.0))
    fail("density_trim_quantile must be in [0, 1), got " + std::to_string(density_trim_quantile));
  if (!(cgal_angle_deg > 0.0 && cgal_angle_deg <= 30.0))
    fail("cgal_angle_deg must be in (0, 30], got " + std::to_string(cgal_angle_deg));
  if (!(cgal_radius > 0.0)) fail("cgal_radius must be > 0, got " + std::to_string(cgal_radius));
  if (!(min_component_area_fraction >= 0.0 && min_component_area_fraction < 1.0))
    fail("min_component_area_fraction must be in [0, 1), got " + std::to_string(min_component_area_fraction));
  if (threads < 0) fail("threads must be >= 0, got " + std::to_string(threads));
  if (!(thin_width >= 0.0 && thin_width <= 16.0))
    fail("thin_width must be in [0, 16] cells (0 = off), got " + std::to_string(thin_width));
  if (!(cgal_distance > 0.0)) fail("cgal_distance must be > 0, got " + std::to_string(cgal_distance));
}

namespace {

/// Keeps the component of largest area (largest_only) or those with at least `fraction` of its
/// area; returns how many were removed.
int filter_components(TriangleMesh& mesh, bool largest_only, double fraction) {
  std::vector<int> comp;
  const int nc = face_components(mesh.F, comp);
  if (nc <= 1) return 0;
  std::vector<double> area(static_cast<std::size_t>(nc), 0.0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    area[static_cast<std::size_t>(comp[static_cast<std::size_t>(f)])] += 0.5 * (b - a).cross(c - a).norm();
  }
  const int best = static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin());
  std::vector<char> keep(static_cast<std::size_t>(nc), 0);
  int removed = 0;
  for (int c = 0; c < nc; ++c) {
    keep[static_cast<std::size_t>(c)] = largest_only ? c == best : area[static_cast<std::size_t>(c)] >= fraction * area[static_cast<std::size_t>(best)];
    removed += keep[static_cast<std::size_t>(c)] ? 0 : 1;
  }
  if (removed == 0) return 0;
  Faces F(mesh.F.rows(), 3);
  Eigen::Index k = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (keep[static_cast<std::size_t>(comp[static_cast<std::size_t>(f)])]) F.row(k++) = mesh.F.row(f);
  F.conservativeResize(k, 3);
  mesh.F = std::move(F);
  remove_unreferenced_vertices(mesh);
  return removed;
}

// BaseSurfaceParams::depth 0: the starting depth, the share of the points on thin walls or slots
// above which a level is added, and the width in cells that an indicator function resolves.
constexpr int kStartDepth = 6;
constexpr double kThinShare = 0.02;
constexpr double kResolvedCells = 2.0;

// The automatic depth's test points: every 4th up to 4 x kThinTestPoints points, then
// kThinTestPoints of them. Its balls have a fixed size in cells, so they hold more points the denser
// the cloud; testing every 4th point of a million took most of step 6 (perf: the ball queries were
// 42% of `rfeps reconstruct` on a 1M-point consolidated block).
constexpr Eigen::Index kThinTestPoints = 37500;
int thin_test_stride(Eigen::Index n) {
  return static_cast<int>(std::max<Eigen::Index>(4, (n + kThinTestPoints - 1) / kThinTestPoints));
}

// The octree's cell width at `depth` (Open3D: the bounding cube of the points, scaled by `scale`).
double cell_width(const PointCloud& cloud, double scale, int depth) {
  const Eigen::RowVector3d ext = cloud.P.colwise().maxCoeff() - cloud.P.colwise().minCoeff();
  return scale * ext.maxCoeff() / std::ldexp(1.0, depth);
}

TriangleMesh open3d_poisson(const PointCloud& cloud, const BaseSurfaceParams& p, int depth, int& trimmed) {
  open3d::geometry::PointCloud pcd;
  const auto n = static_cast<std::size_t>(cloud.size());
  pcd.points_.resize(n);
  pcd.normals_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pcd.points_[i] = cloud.P.row(static_cast<Eigen::Index>(i)).transpose();
    pcd.normals_[i] = cloud.N.row(static_cast<Eigen::Index>(i)).transpose();
  }
  auto [mesh, density] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
      pcd, static_cast<std::size_t>(depth), 0.0f, static_cast<float>(p.scale), p.linear_fit,
      p.threads > 0 ? p.threads : -1);
  if (!mesh || mesh->triangles_.empty())
    throw InvalidInputError("base surface: screened Poisson returned an empty surface");
  trimmed = 0;
  if (p.density_trim_quantile > 0.0 && density.size() == mesh->vertices_.size()) {
    std::vector<double> sorted = density;
    const auto q = static_cast<std::size_t>(p.density_trim_quantile * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(q), sorted.end());
    const double thr = sorted[q];
    std::vector<bool> remove(density.size());
    for (std::size_t v = 0; v < density.size(); ++v) {
      remove[v] = density[v] < thr;
      trimmed += remove[v] ? 1 : 0;
    }
    mesh->RemoveVerticesByMask(remove);
  }
  TriangleMesh out;
  out.V.resize(static_cast<Eigen::Index>(mesh->vertices_.size()), 3);
  for (std::size_t v = 0; v < mesh->vertices_.size(); ++v)
    out.V.row(static_cast<Eigen::Index>(v)) = mesh->vertices_[v].transpose();
  out.F.resize(static_cast<Eigen::Index>(mesh->triangles_.size()), 3);
  for (std::size_t f = 0; f < mesh->triangles_.size(); ++f)
    out.F.row(static_cast<Eigen::Index>(f)) = mesh->triangles_[f].transpose();
  return out;
}

// A second sheet's normals lie within this angle of antiparallel (step 1's filter angle).
constexpr double kOppositeDeg = 30.0;

// The points of the ball of radius `radius` about point i (into idx, d2) whose normals are within
// 30 degrees of antiparallel to n_i, by their distance along n_i: behind the point (h < 0) or in front.
void opposite_sheet(const PointCloud& cloud, const KdTree& tree, Eigen::Index i, double radius, std::vector<int>& idx,
                    std::vector<double>& d2, std::vector<double>& behind, std::vector<double>& ahead) {
  const double cos_opposite = std::cos(kOppositeDeg * M_PI / 180.0);
  const Eigen::Vector3d p = cloud.P.row(i).transpose(), ni = cloud.N.row(i).transpose();
  tree.radius(p, radius, idx, d2, false);
  behind.clear();
  ahead.clear();
  for (int j : idx) {
    if (cloud.N.row(j).dot(ni) >= -cos_opposite) continue;
    const double h = (cloud.P.row(j).transpose() - p).dot(ni);
    (h < 0 ? behind : ahead).push_back(std::abs(h));
  }
}

}  // namespace

double thin_feature_fraction(const PointCloud& cloud, double width, double radius, int stride) {
  if (!cloud.has_normals()) throw InvalidInputError("thin_feature_fraction: the cloud has no normals");
  if (stride < 1) throw InvalidInputError("thin_feature_fraction: stride must be >= 1");
  const Eigen::Index n = cloud.P.rows();
  if (n == 0) return 0;
  const KdTree tree(cloud.P);
  std::vector<std::uint8_t> thin(static_cast<std::size_t>((n + stride - 1) / stride), 0);
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2, behind, ahead;
#pragma omp for schedule(dynamic, 64)
    for (Eigen::Index t = 0; t < static_cast<Eigen::Index>(thin.size()); ++t) {
      opposite_sheet(cloud, tree, t * stride, radius, idx, d2, behind, ahead);
      const double need = 0.2 * static_cast<double>(idx.size());
      const auto median_below = [&](std::vector<double>& v) {
        if (static_cast<double>(v.size()) < need || v.empty()) return false;
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        return v[v.size() / 2] < width;
      };
      thin[static_cast<std::size_t>(t)] = median_below(behind) || median_below(ahead);
    }
  }
  std::size_t k = 0;
  for (std::uint8_t c : thin) k += c;
  return static_cast<double>(k) / static_cast<double>(thin.size());
}

Points resolve_thin_features(const PointCloud& cloud, double width, int* moved) {
  if (!cloud.has_normals()) throw InvalidInputError("resolve_thin_features: the cloud has no normals");
  const Eigen::Index n = cloud.P.rows();
  Points Q = cloud.P;
  if (moved) *moved = 0;
  if (n == 0 || !(width > 0)) return Q;
  const double cos_opposite = std::cos(kOppositeDeg * M_PI / 180.0);
  // Candidates first: the points with at least one point facing the other way within `width`,
  // found in six bins of the points by the dominant axis (and sign) of their normal. A normal of
  // bin e lies within acos(1 / sqrt 3) of e, so one within 30 degrees of -n_i can only be in a bin
  // with e . -n_i >= cos(30 + 54.74 degrees); on thick parts these bins hold no point near p_i,
  // and the full ball is read only for the candidates (the same shifts, a fraction of the cost).
  const double reach = std::cos(kOppositeDeg * M_PI / 180.0 + std::acos(1.0 / std::sqrt(3.0))) - 1e-9;
  std::vector<int> bin_rows[6];
  const auto bin_of = [](const Eigen::RowVector3d& m) {
    Eigen::Index a = 0;
    m.cwiseAbs().maxCoeff(&a);
    return static_cast<int>(2 * a + (m(a) >= 0 ? 0 : 1));
  };
  for (Eigen::Index i = 0; i < n; ++i) bin_rows[bin_of(cloud.N.row(i))].push_back(static_cast<int>(i));
  std::vector<KdTree> bin_tree;
  bin_tree.reserve(6);
  for (int b = 0; b < 6; ++b) bin_tree.emplace_back(permute_rows(cloud.P, bin_rows[b]));
  std::vector<std::uint8_t> candidate(static_cast<std::size_t>(n), 0);
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(dynamic, 256)
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = cloud.P.row(i).transpose(), ni = cloud.N.row(i).transpose();
      for (int b = 0; b < 6 && !candidate[static_cast<std::size_t>(i)]; ++b) {
        const double e = (b % 2 == 0 ? -1.0 : 1.0) * ni(b / 2);  // e_b . -n_i
        if (e < reach || bin_rows[b].empty()) continue;
        bin_tree[static_cast<std::size_t>(b)].radius(p, width, idx, d2, false);
        for (int k : idx)
          if (cloud.N.row(bin_rows[b][static_cast<std::size_t>(k)]).dot(ni) < -cos_opposite) {
            candidate[static_cast<std::size_t>(i)] = 1;
            break;
          }
      }
    }
  }
  const KdTree tree(cloud.P);
  int count = 0;
#pragma omp parallel reduction(+ : count)
  {
    std::vector<int> idx;
    std::vector<double> d2, behind, ahead;
#pragma omp for schedule(dynamic, 64)
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!candidate[static_cast<std::size_t>(i)]) continue;
      opposite_sheet(cloud, tree, i, width, idx, d2, behind, ahead);
      // Two sheets: at least a fifth of the ball faces the other way, and at least a fifth faces
      // the point's way (a point of a thin wall or slot sees about half of each; a few scattered
      // flipped normals are no second sheet to a correct point, and a flipped point, whose ball
      // faces the other way almost entirely, has no sheet of its own), behind the point or in
      // front of it, at the median distance along the normal.
      const double all = static_cast<double>(idx.size());
      const double opposite = static_cast<double>(behind.size() + ahead.size());
      if (5 * opposite < all || 5 * (all - opposite) < all) continue;
      const auto median = [&](std::vector<double>& v) {
        if (v.empty() || 5 * static_cast<double>(v.size()) < all) return width;
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        return v[v.size() / 2];
      };
      const double wall = median(behind), slot = median(ahead);
      if (!(std::min(wall, slot) < width)) continue;
      // A wall's sheets move apart outward (+n), a slot's away from the opening (-n).
      const double shift = 0.5 * (width - std::min(wall, slot));
      Q.row(i) += (wall <= slot ? shift : -shift) * cloud.N.row(i);
      ++count;
    }
  }
  if (moved) *moved = count;
  return Q;
}

BaseSurfaceResult base_surface(const PointCloud& cloud, const BaseSurfaceParams& params,
                               double delta) {
  params.validate();
  cloud.validate("base surface input");
  if (!cloud.has_normals())
    throw InvalidInputError("base surface: the point cloud has no normals (oriented normals are required)");
  if (cloud.size() < 4)
    throw InvalidInputError("base surface: need at least 4 points, got " + std::to_string(cloud.size()));
  if (!(delta > 0) || !std::isfinite(delta))
    throw InvalidInputError("base surface: the spacing delta must be positive, got " + std::to_string(delta));
  Stopwatch sw;
  BaseSurfaceResult r;
  if (params.backend == PoissonBackend::Open3DScreened) {
    r.depth = params.depth;
    if (r.depth == 0) {
      // Automatic depth (BaseSurfaceParams::depth): finer while thin walls or slots need it and the
      // sampling supports it.
      r.depth = kStartDepth;
      const double radius = kResolvedCells * cell_width(cloud, params.scale, kStartDepth);
      for (;;) {
        r.thin_fraction = thin_feature_fraction(cloud, kResolvedCells * cell_width(cloud, params.scale, r.depth), radius,
                                                thin_test_stride(cloud.size()));
        if (r.thin_fraction <= kThinShare || r.depth >= 12 || cell_width(cloud, params.scale, r.depth + 1) < delta) break;
        ++r.depth;
      }
    }
    if (params.thin_width > 0) {
      PointCloud widened;
      widened.N = cloud.N;
      widened.P = resolve_thin_features(cloud, params.thin_width * cell_width(cloud, params.scale, r.depth), &r.thin_moved);
      r.mesh = open3d_poisson(widened, params, r.depth, r.trimmed_vertices);
    } else {
      r.mesh = open3d_poisson(cloud, params, r.depth, r.trimmed_vertices);
    }
  }
  else
    r.mesh = detail::cgal_poisson(cloud, params, delta);
  remove_unreferenced_vertices(r.mesh);
  if (params.keep_largest_component || params.min_component_area_fraction > 0)
    r.removed_components =
        filter_components(r.mesh, params.keep_largest_component, params.min_component_area_fraction);
  if (r.mesh.F.rows() == 0)
    throw InvalidInputError("base surface: Poisson reconstruction produced no faces");
  // Outward orientation: the projection and the dual orientation (step 7) rely on it.
  if (signed_volume(r.mesh.V, r.mesh.F) < 0) {
    r.mesh.F.col(1).swap(r.mesh.F.col(2));
    r.flipped = true;
  }
  r.seconds = sw.seconds();
  log_info("base surface: depth ", r.depth, ", ", r.mesh.V.rows(), " vertices, ", r.mesh.F.rows(), " faces, ",
           r.removed_components, " components removed, ", r.seconds, " s");
  return r;
}

}  // namespace rfeps::pipeline
