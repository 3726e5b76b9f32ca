#include "pipeline/refine_points.h"

#include "core/errors.h"
#include "core/log.h"
#include "pipeline/neighbourhood.h"

#include "pipeline/lbfgs_minimize.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <utility>

namespace rfeps::pipeline {

void RefinePointsParams::validate() const {
  if (!(angle_deg > 0 && angle_deg <= 180)) throw InvalidInputError("refine_points.angle_deg must be in (0,180]");
}

RefineObjective::RefineObjective(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                 double angle_deg, const std::vector<std::uint8_t>& active)
    : P_(P), N_(N), nb_(nb), delta_(delta), active_(active) {
  const Eigen::Index n = P.rows();
  if (N.rows() != n || nb.size() != static_cast<std::size_t>(n))
    throw InvalidInputError("refine_points: positions, normals and neighbourhoods differ in size");
  if (!(delta > 0)) throw InvalidInputError("refine_points: delta must be > 0");
  if (!active_.empty() && active_.size() != static_cast<std::size_t>(n))
    throw InvalidInputError("refine_points: the active flags do not match the points");
  if (active_.empty()) active_.assign(static_cast<std::size_t>(n), 1);
  const double cos_max = std::cos(angle_deg * 3.14159265358979323846 / 180.0);
  keep_.assign(nb.index.size(), 0);
  for (Eigen::Index i = 0; i < n; ++i)
    for (std::size_t e = nb.offset[static_cast<std::size_t>(i)]; e < nb.offset[static_cast<std::size_t>(i) + 1]; ++e) {
      const int j = nb.index[e];
      // Terms between two fixed points are constants: dropped.
      keep_[e] = j != i && N.row(i).dot(N.row(j)) >= cos_max &&
                 (active_[static_cast<std::size_t>(i)] || active_[static_cast<std::size_t>(j)]);
    }
  for (Eigen::Index i = 0; i < n; ++i)
    for (std::size_t e = nb.offset[static_cast<std::size_t>(i)]; e < nb.offset[static_cast<std::size_t>(i) + 1]; ++e)
      if (keep_[e]) {
        rows_.push_back(static_cast<int>(i));
        break;
      }
  ReverseEntries kept = filter_reverse_entries(transpose_neighbourhoods(nb), [&](std::size_t e) {
    return keep_[e] && active_[static_cast<std::size_t>(nb.index[e])];
  });
  rev_offset_ = std::move(kept.offset);
  rev_entry_ = std::move(kept.entry);
  wj_.assign(nb.index.size(), 0.0);
  gown_.assign(static_cast<std::size_t>(n), 0.0);
  f_.assign(static_cast<std::size_t>(n), 0.0);
  q_.resize(n, 3);
}

// f_ij = |d|^2 (d.n_i)^2, d = q_i - q_j, q = p + delta x n:
// df_ij/dd = 2 (d.n_i)^2 d + 2 |d|^2 (d.n_i) n_i =: w; df/dx_i = delta w.n_i, df/dx_j = -delta w.n_j.
double RefineObjective::operator()(const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  const Eigen::Index n = P_.rows();
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) q_.row(i) = P_.row(i) + delta_ * x(i) * N_.row(i);
  std::fill(f_.begin(), f_.end(), 0.0);
  const auto nrows = static_cast<std::ptrdiff_t>(rows_.size());
#pragma omp parallel for schedule(dynamic, 512)
  for (std::ptrdiff_t r = 0; r < nrows; ++r) {
    const Eigen::Index i = rows_[static_cast<std::size_t>(r)];
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Vector3d qi = q_.row(i).transpose(), ni = N_.row(i).transpose();
    double f = 0, gi = 0;
    for (std::size_t e = nb_.offset[s]; e < nb_.offset[s + 1]; ++e) {
      if (!keep_[e]) continue;
      const int j = nb_.index[e];
      const Eigen::Vector3d d = qi - q_.row(j).transpose();
      const double a = d.dot(ni), dd = d.squaredNorm();
      f += dd * a * a;
      if (grad) {
        // w.n_i = 2 a^3 + 2 |d|^2 a (n_i unit), summed into point i here; w.n_j is gathered by j.
        gi += 2.0 * a * (a * a + dd);
        if (active_[static_cast<std::size_t>(j)])
          wj_[e] = -delta_ * 2.0 * a * (a * d.dot(N_.row(j).transpose()) + dd * ni.dot(N_.row(j).transpose()));
      }
    }
    f_[s] = f;
    gown_[s] = delta_ * gi;
  }
  double f = 0;
  for (double v : f_) f += v;
  if (!grad) return f;
  grad->resize(n);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    double g = 0;
    if (!active_[s]) {
      (*grad)(i) = 0;
      continue;
    }
    g += gown_[s];
    for (std::size_t t = rev_offset_[s]; t < rev_offset_[s + 1]; ++t) g += wj_[rev_entry_[t]];
    (*grad)(i) = g;
  }
  return f;
}

RefinePointsResult refine_points(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                 const std::vector<std::uint8_t>& in_zone, const RefinePointsParams& params) {
  params.validate();
  if (in_zone.size() != static_cast<std::size_t>(P.rows()))
    throw InvalidInputError("refine_points: the edge-zone labels do not match the points");
  std::vector<std::uint8_t> active;  // empty = all
  if (params.scope == RefineScope::EdgeZone) active = in_zone;
  if (params.scope == RefineScope::NearEdgeZone) {
    active = in_zone;
    std::vector<std::uint8_t> next = active;  // one ring of neighbours around the zone
    for (std::size_t i = 0; i < active.size(); ++i)
      if (active[i])
        for (const int* j = nb.begin(i); j != nb.end(i); ++j) next[static_cast<std::size_t>(*j)] = 1;
    active = std::move(next);
  }
  RefineObjective obj(P, N, nb, delta, params.angle_deg, active);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(P.rows());
  RefinePointsResult res;
  res.variables = active.empty() ? static_cast<std::size_t>(P.rows())
                                 : static_cast<std::size_t>(std::count(active.begin(), active.end(), 1));
  const double f0 = obj(x, nullptr);
  res.objective_initial = f0;
  res.objective_final = f0;
  res.N = N;
  const detail::LbfgsOutcome lo = detail::lbfgs_minimize(obj, x, f0, kRefineIterations, "refine_points");
  res.iterations = lo.iterations;
  res.objective_final = lo.objective_final;
  res.P.resize(P.rows(), 3);
  res.eps.resize(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    res.P.row(i) = P.row(i) + delta * x(i) * N.row(i);
    res.eps[static_cast<std::size_t>(i)] = delta * x(i);
  }
  return res;
}

}  // namespace rfeps::pipeline
