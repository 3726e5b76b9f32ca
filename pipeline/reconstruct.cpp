#include "pipeline/reconstruct.h"

#include "core/errors.h"
#include "core/spacing.h"
#include "core/stopwatch.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <string>

namespace rfeps::pipeline {

void ReconstructionParams::validate() const {
  base.validate();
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

  {
    Stopwatch sw;
    r.base_stats = base_surface(cloud, params.base, r.delta);
    r.base_mesh = std::move(r.base_stats.mesh);
    r.base_stats.mesh = TriangleMesh{};
    r.spr_seconds = sw.seconds();
  }
  report(0.5);

  {
    Stopwatch sw;
    r.dual_stats = restricted_power_dual(cloud.P, cloud.labels, r.base_mesh, r.delta, params.power);
    r.rpd_seconds = sw.seconds();
  }
  report(0.8);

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
