#include "pipeline/reconstruct.h"

#include "core/errors.h"
#include "core/knn.h"
#include "core/spacing.h"
#include "core/stopwatch.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace rfeps::pipeline {

void SheetFallbackParams::validate() const {
  if (!std::isfinite(noise_ratio))
    throw InvalidInputError("reconstruction parameters: sheet_fallback.noise_ratio must be finite (< 0 = unknown)");
}

void ReconstructionParams::validate() const {
  base.validate();
  sheet_fallback.validate();
  power.validate();
  repair.validate();
  features.validate();
  if (!(delta >= 0.0) || !std::isfinite(delta))
    throw InvalidInputError("reconstruction parameters: delta must be >= 0 (0 = automatic), got " +
                            std::to_string(delta));
}

double ReconstructionParams::resolved_delta(const Points& P) const {
  const double d = delta > 0 ? delta : average_spacing(P, 6);
  if (!(d > 0)) throw InvalidInputError("reconstruct: the point spacing is zero (all points coincide?)");
  return d;
}

namespace {

/// Steps 6-7 and the repair on `cloud` with spacing `delta`, into r (mesh, vertex_index, base,
/// dual, repair, check, times). Progress runs from `from` over `span`.
template <class Report>
void surface_of(const PointCloud& cloud, const ReconstructionParams& params, double delta, double from,
                double span, const Report& report, ReconstructionResult& r) {
  {
    Stopwatch sw;
    r.base_stats = base_surface(cloud, params.base, delta);
    r.base_mesh = std::move(r.base_stats.mesh);
    r.base_stats.mesh = TriangleMesh{};
    r.spr_seconds = sw.seconds();
  }
  report(from + 0.5 * span);
  {
    Stopwatch sw;
    r.dual_stats = restricted_power_dual(cloud.P, cloud.labels, r.base_mesh, delta, params.power);
    r.rpd_seconds = sw.seconds();
  }
  report(from + 0.8 * span);
  {
    Stopwatch sw;
    TriangleMesh m;
    m.V = cloud.P;  // the dual copied back onto the unprojected points
    m.F = std::move(r.dual_stats.F);
    r.dual_stats.F = Faces{};
    if (m.F.rows() == 0)
      throw InvalidInputError("reconstruct: the restricted dual is empty (no power-diagram edge meets the base surface)");
    r.repair = repair_mesh(m, params.repair);
    remove_unreferenced_vertices(m, &r.vertex_index);
    r.mesh = std::move(m);
    r.check = check_mesh(r.mesh);
    r.valid = r.check.valid();
    r.repair_seconds = sw.seconds();
  }
}

}  // namespace

int sheet_depth(const PointCloud& sheet, double scale, double offset, int oriented_depth) {
  const double extent = (sheet.P.colwise().maxCoeff() - sheet.P.colwise().minCoeff()).maxCoeff();
  int depth = std::max(oriented_depth, 4);
  while (depth < kMaxSheetDepth && scale * extent / std::ldexp(1.0, depth) > offset) ++depth;
  return depth;
}

double bridged_area_fraction(const TriangleMesh& mesh, const KdTree& points, double distance) {
  if (mesh.F.rows() == 0 || points.size() == 0) return 0.0;
  const auto nf = static_cast<std::size_t>(mesh.F.rows());
  std::vector<double> area(nf), dist(nf);
#pragma omp parallel for schedule(static)
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    std::vector<int> idx;
    std::vector<double> d2;
    points.knn((a + b + c) / 3.0, 1, idx, d2);
    area[static_cast<std::size_t>(f)] = 0.5 * (b - a).cross(c - a).norm();
    dist[static_cast<std::size_t>(f)] = d2.empty() ? 0.0 : std::sqrt(d2[0]);
  }
  double total = 0, bridged = 0;  // summed in face order: independent of the thread count
  for (std::size_t f = 0; f < nf; ++f) {
    total += area[f];
    if (dist[f] > distance) bridged += area[f];
  }
  return total > 0 ? bridged / total : 0.0;
}

PointCloud thickened_sheet(const PointCloud& cloud, double offset) {
  const Eigen::Index n = cloud.P.rows();
  PointCloud s;
  s.P.resize(2 * n, 3);
  s.N.resize(2 * n, 3);
  s.P.topRows(n) = cloud.P + offset * cloud.N;
  s.P.bottomRows(n) = cloud.P - offset * cloud.N;
  s.N.topRows(n) = cloud.N;
  s.N.bottomRows(n) = -cloud.N;
  if (cloud.has_labels()) {
    s.labels = cloud.labels;
    s.labels.insert(s.labels.end(), cloud.labels.begin(), cloud.labels.end());
  }
  return s;
}

ReconstructionResult reconstruct(const PointCloud& cloud, const ReconstructionParams& params,
                                 const ProgressCallback& progress) {
  Stopwatch total;
  params.validate();
  cloud.validate("reconstruct input");
  if (cloud.size() == 0) throw InvalidInputError("reconstruct: the point cloud is empty");
  if (!cloud.has_normals())
    throw InvalidInputError(
        "reconstruct: the point cloud has no normals; reconstruction needs oriented normals "
        "(run the consolidation steps first, or provide x y z nx ny nz)");
  if (cloud.size() < 7)
    throw InvalidInputError("reconstruct: need at least 7 points, got " + std::to_string(cloud.size()));
  {
    // A closed surface needs a 3D extent: reject (numerically) coplanar or collinear inputs.
    const Eigen::RowVector3d mean = cloud.P.colwise().mean();
    const Eigen::Matrix3d C = (cloud.P.rowwise() - mean).transpose() * (cloud.P.rowwise() - mean);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues();
    if (!(ev[2] > 0)) throw InvalidInputError("reconstruct: all points coincide");
    if (std::sqrt(std::max(ev[0], 0.0)) <= 1e-9 * std::sqrt(ev[2]))
      throw InvalidInputError("reconstruct: all points are coplanar (or collinear); a closed surface needs a 3D extent");
  }
  auto report = [&](double f) {
    if (progress && !progress(f)) throw Cancelled("reconstruct: cancelled");
  };
  report(0.0);

  ReconstructionResult r;
  r.delta = params.resolved_delta(cloud.P);
  surface_of(cloud, params, r.delta, 0.0, 0.9, report, r);
  const KdTree tree(cloud.P);
  r.bridged_fraction = bridged_area_fraction(r.mesh, tree, kBridgedDistance * r.delta);

  if (params.sheet_fallback.mode == SheetFallbackParams::Mode::Auto &&
      params.sheet_fallback.noise_ratio >= kMergeableNoiseRatio &&
      r.bridged_fraction > kMaxBridgedFraction) {
    const double e = kSheetOffset * r.delta;
    const PointCloud sheet = thickened_sheet(cloud, e);
    ReconstructionParams fp = params;
    // The shell's two copies are already apart by more than its cells (sheet_depth).
    fp.base.thin_width = 0;
    if (params.base.backend == PoissonBackend::Open3DScreened && params.base.depth == 0)
      fp.base.depth = sheet_depth(sheet, params.base.scale, e, r.base_stats.depth);
    ReconstructionResult f;
    f.delta = r.delta;  // the spacing of the sheet, not of its two copies
    try {
      surface_of(sheet, fp, r.delta, 0.72, 0.25, report, f);
      f.fallback_bridged_fraction = bridged_area_fraction(f.mesh, tree, kBridgedDistance * r.delta);
    } catch (const InvalidInputError& err) {
      log_warning("reconstruct: the sheet fallback failed (", err.what(), "); keeping the oriented surface");
    }
    r.fallback_bridged_fraction = f.fallback_bridged_fraction;
    log_info("reconstruct: ", r.bridged_fraction * 100, "% of the surface farther than ", kBridgedDistance,
             " delta from every point; the sheet fallback's ", f.fallback_bridged_fraction * 100, "%");
    if (f.fallback_bridged_fraction >= 0 && f.fallback_bridged_fraction < r.bridged_fraction) {
      const int n = static_cast<int>(cloud.size());
      for (int& v : f.vertex_index) v %= n;
      f.bridged_fraction = r.bridged_fraction;
      f.sheet_fallback = true;
      f.spr_seconds += r.spr_seconds;
      f.rpd_seconds += r.rpd_seconds;
      f.repair_seconds += r.repair_seconds;
      r = std::move(f);  // vertex_index now names rows of `cloud`, as for the oriented surface
    }
  }
  report(0.95);

  {
    Stopwatch sw;
    std::vector<char> edge(static_cast<std::size_t>(r.mesh.V.rows()), 0);
    if (cloud.has_labels())
      for (std::size_t v = 0; v < edge.size(); ++v)
        edge[v] = cloud.labels[static_cast<std::size_t>(r.vertex_index[v])] ==
                  static_cast<std::uint8_t>(PointLabel::EdgePoint);
    r.features = extract_feature_lines(r.mesh, edge, params.features);
    r.feature_seconds = sw.seconds();
  }
  r.total_seconds = total.seconds();
  if (!r.valid)
    log_warning("reconstruct: output guarantee failed after repair: ", r.check.boundary_edges,
                " boundary edges, ", r.check.nonmanifold_edges, " non-manifold edges, ",
                r.check.nonmanifold_vertices, " non-manifold vertices, ", r.check.inconsistent_edges,
                " inconsistent edges, ", r.check.degenerate_faces, " degenerate faces, volume ",
                r.check.volume);
  log_info("reconstruct: ", r.mesh.V.rows(), " vertices, ", r.mesh.F.rows(), " faces, SPR ",
           r.spr_seconds, " s, RPD ", r.rpd_seconds, " s, repair changes ", r.repair.changes());
  report(1.0);
  return r;
}

}  // namespace rfeps::pipeline
