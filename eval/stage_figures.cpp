#include "eval/stage_figures.h"

#include "core/errors.h"
#include "core/normalize.h"
#include "eval/closest_point.h"
#include "gt/sampling.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rfeps::eval {

struct StageFigures::Impl {
  Similarity sim;
  TriangleMesh gt;  // normalized
  std::unique_ptr<ClosestPointIndex> index;
};

StageFigures::StageFigures(const TriangleMesh& gt) : impl_(std::make_unique<Impl>()) {
  if (gt.F.rows() == 0) throw InvalidInputError("stage figures: the ground truth has no faces");
  impl_->sim = fit_normalization(gt.V, Normalization::UnitDiagonal);
  impl_->gt = gt;
  impl_->sim.apply(impl_->gt.V);
  impl_->index = std::make_unique<ClosestPointIndex>(impl_->gt, "GT mesh");
}

StageFigures::~StageFigures() = default;

namespace {
double mean_sq(const std::vector<double>& d) {
  double s = 0;
  for (double v : d) s += v * v;
  return d.empty() ? 0.0 : s / static_cast<double>(d.size());
}
double quantile(std::vector<double> d, double q) {
  if (d.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(d.size() - 1));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  return d[k];
}
}  // namespace

nlohmann::json StageFigures::points(const Points& P, const Points* N) const {
  nlohmann::json j = {{"points", P.rows()}};
  if (P.rows() == 0) return j;
  Points Q = P;
  impl_->sim.apply(Q);
  const ClosestPoints cp = impl_->index->query_all(Q);
  const double msd = mean_sq(cp.distance);
  j["msd"] = msd;
  j["rms"] = std::sqrt(msd);
  j["p95"] = quantile(cp.distance, 0.95);
  if (N && N->rows() == P.rows()) {
    const Points& FN = impl_->index->face_normals();
    std::size_t flipped = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (N->row(i).dot(FN.row(cp.face[static_cast<std::size_t>(i)])) < -0.5) ++flipped;
    j["flipped"] = static_cast<double>(flipped) / static_cast<double>(P.rows());
  }
  return j;
}

nlohmann::json StageFigures::surface(const TriangleMesh& S, std::size_t n, double far) const {
  if (S.F.rows() == 0) return {{"faces", 0}};
  TriangleMesh T = S;
  impl_->sim.apply(T.V);
  const ClosestPointIndex t_index(T, "surface");
  const gt::SurfaceSamples gs = gt::sample_surface(impl_->gt, n, 11);
  const gt::SurfaceSamples ts = gt::sample_surface(T, n, 12);
  const std::vector<double> d_gt = t_index.distances(gs.P);
  const std::vector<double> d_t = impl_->index->distances(ts.P);
  std::size_t nfar = 0;
  for (double d : d_t) nfar += d > far ? 1 : 0;
  const double a = mean_sq(d_gt), b = mean_sq(d_t);
  return {{"faces", S.F.rows()}, {"cd", a + b}, {"cd_gt_to_surface", a}, {"cd_surface_to_gt", b},
          {"far_fraction", static_cast<double>(nfar) / static_cast<double>(d_t.size())}, {"far_distance", far}};
}

}  // namespace rfeps::eval
