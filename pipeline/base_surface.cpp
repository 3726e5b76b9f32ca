// Step 6 (paper Sec. 3.4): screened Poisson base surface through Open3D; the CGAL backend is in
// base_surface_cgal.cpp. Open3D's headers stay in this file.
#include "pipeline/base_surface.h"

#include "core/errors.h"
#include "core/log.h"
#include "core/stopwatch.h"
#include "pipeline/mesh_check.h"

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace rfeps::pipeline {

void BaseSurfaceParams::validate() const {
  auto fail = [](const std::string& m) { throw InvalidInputError("base surface parameters: " + m); };
  if (depth < 4 || depth > 12) fail("depth must be in [4, 12], got " + std::to_string(depth));
  if (!(scale >= 1.0 && scale <= 4.0)) fail("scale must be in [1, 4], got " + std::to_string(scale));
  if (!(density_trim_quantile >= 0.0 && density_trim_quantile < 1.0))
    fail("density_trim_quantile must be in [0, 1), got " + std::to_string(density_trim_quantile));
  if (!(cgal_angle_deg > 0.0 && cgal_angle_deg <= 30.0))
    fail("cgal_angle_deg must be in (0, 30], got " + std::to_string(cgal_angle_deg));
  if (!(cgal_radius > 0.0)) fail("cgal_radius must be > 0, got " + std::to_string(cgal_radius));
  if (!(min_component_area_fraction >= 0.0 && min_component_area_fraction < 1.0))
    fail("min_component_area_fraction must be in [0, 1), got " + std::to_string(min_component_area_fraction));
  if (threads < 0) fail("threads must be >= 0, got " + std::to_string(threads));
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

TriangleMesh open3d_poisson(const PointCloud& cloud, const BaseSurfaceParams& p, int& trimmed) {
  open3d::geometry::PointCloud pcd;
  const auto n = static_cast<std::size_t>(cloud.size());
  pcd.points_.resize(n);
  pcd.normals_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pcd.points_[i] = cloud.P.row(static_cast<Eigen::Index>(i)).transpose();
    pcd.normals_[i] = cloud.N.row(static_cast<Eigen::Index>(i)).transpose();
  }
  auto [mesh, density] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
      pcd, static_cast<std::size_t>(p.depth), 0.0f, static_cast<float>(p.scale), p.linear_fit,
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

}  // namespace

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
  if (params.backend == PoissonBackend::Open3DScreened)
    r.mesh = open3d_poisson(cloud, params, r.trimmed_vertices);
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
  log_info("base surface: ", r.mesh.V.rows(), " vertices, ", r.mesh.F.rows(), " faces, ",
           r.removed_components, " components removed, ", r.seconds, " s");
  return r;
}

}  // namespace rfeps::pipeline
