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
  if (max_iterations < 0) throw InvalidInputError("refine_points.max_iterations must be >= 0");
  if (!(relative_tolerance >= 0)) throw InvalidInputError("refine_points.relative_tolerance must be >= 0");
  if (memory < 1) throw InvalidInputError("refine_points.memory must be >= 1");
  if (rings < 1) throw InvalidInputError("refine_points.rings must be >= 1");
  if (gauss_newton_iterations < 0) throw InvalidInputError("refine_points.gauss_newton_iterations must be >= 0");
  if (cg_iterations < 1) throw InvalidInputError("refine_points.cg_iterations must be >= 1");
  if (!(cg_tolerance > 0 && cg_tolerance < 1)) throw InvalidInputError("refine_points.cg_tolerance must be in (0,1)");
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

namespace {

// Gauss-Newton normal equations J^T J s = -J^T rho over the free variables: per active point its
// offset x_i, and with free normals two tangent rotations (a_i, b_i) of n_i. Each residual rho_e
// (one per kept entry e = (i -> j)) depends on at most 4 variables: x_i, x_j, a_i, b_i. CSR with
// a fixed pattern; each row is filled and multiplied by one thread in a fixed order, so results
// do not depend on the thread count.
struct GaussNewtonSystem {
  std::size_t nvar = 0;
  std::vector<int> var_x;                           // per point: variable of x_i, or -1
  std::vector<int> var_a;                           // per point: variable of a_i (b_i = +1), or -1
  std::vector<std::array<int, 4>> evar;             // per entry: its variables (-1 = none)
  std::vector<std::size_t> uses_ptr;                // per variable: entries using it
  std::vector<std::pair<std::size_t, int>> uses;    // (entry, position in evar)
  std::vector<std::size_t> row_ptr;
  std::vector<int> col;
  std::vector<double> val;
  std::vector<std::size_t> diag_slot;
};

GaussNewtonSystem build_system(const Neighbourhoods& nb, const std::vector<char>& keep,
                               const std::vector<std::uint8_t>& active, const std::vector<std::uint8_t>& free_normal) {
  GaussNewtonSystem S;
  const std::size_t n = nb.size();
  S.var_x.assign(n, -1);
  S.var_a.assign(n, -1);
  int v = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!active[k]) continue;
    S.var_x[k] = v++;
    if (!free_normal.empty() && free_normal[k]) {
      S.var_a[k] = v;
      v += 2;
    }
  }
  S.nvar = static_cast<std::size_t>(v);
  S.evar.assign(nb.index.size(), {-1, -1, -1, -1});
  std::vector<std::size_t> count(S.nvar + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = nb.offset[i]; e < nb.offset[i + 1]; ++e) {
      if (!keep[e]) continue;
      const auto j = static_cast<std::size_t>(nb.index[e]);
      auto& ev = S.evar[e];
      ev = {S.var_x[i], S.var_x[j], S.var_a[i], S.var_a[i] >= 0 ? S.var_a[i] + 1 : -1};
      for (int t = 0; t < 4; ++t)
        if (ev[static_cast<std::size_t>(t)] >= 0) ++count[static_cast<std::size_t>(ev[static_cast<std::size_t>(t)]) + 1];
    }
  S.uses_ptr.assign(S.nvar + 1, 0);
  for (std::size_t w = 0; w < S.nvar; ++w) S.uses_ptr[w + 1] = S.uses_ptr[w] + count[w + 1];
  S.uses.resize(S.uses_ptr[S.nvar]);
  std::vector<std::size_t> fill(S.uses_ptr.begin(), S.uses_ptr.end() - 1);
  for (std::size_t e = 0; e < S.evar.size(); ++e)  // increasing e: a fixed order per row
    for (int t = 0; t < 4; ++t) {
      const int w = S.evar[e][static_cast<std::size_t>(t)];
      if (w >= 0) S.uses[fill[static_cast<std::size_t>(w)]++] = {e, t};
    }
  S.row_ptr.assign(S.nvar + 1, 0);
  S.diag_slot.assign(S.nvar, 0);
  std::vector<int> cols;
  for (std::size_t w = 0; w < S.nvar; ++w) {
    cols.clear();
    for (std::size_t u = S.uses_ptr[w]; u < S.uses_ptr[w + 1]; ++u)
      for (int c : S.evar[S.uses[u].first])
        if (c >= 0) cols.push_back(c);
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    if (cols.empty()) cols.push_back(static_cast<int>(w));
    const std::size_t base = S.col.size();
    S.col.insert(S.col.end(), cols.begin(), cols.end());
    S.row_ptr[w + 1] = S.col.size();
    const auto it = std::lower_bound(cols.begin(), cols.end(), static_cast<int>(w));
    S.diag_slot[w] = base + static_cast<std::size_t>(it - cols.begin());
  }
  S.val.assign(S.col.size(), 0.0);
  return S;
}

double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0;  // serial: the same sum for any thread count
  for (Eigen::Index i = 0; i < a.size(); ++i) s += a(i) * b(i);
  return s;
}

// Jacobi-preconditioned CG for S y = b from y = 0; returns the iteration count.
int conjugate_gradients(const GaussNewtonSystem& S, const Eigen::VectorXd& b, int max_iterations, double tolerance,
                        Eigen::VectorXd& y) {
  const auto m = static_cast<Eigen::Index>(S.nvar);
  y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd inv_diag(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const double d = S.val[S.diag_slot[static_cast<std::size_t>(r)]];
    inv_diag(r) = d > 0 ? 1.0 / d : 0.0;
  }
  Eigen::VectorXd res = b, z = inv_diag.cwiseProduct(res), p = z, Ap(m);
  double rz = dot(res, z);
  const double stop = tolerance * std::sqrt(dot(b, b));
  int it = 0;
  while (it < max_iterations && std::sqrt(dot(res, res)) > stop) {
#pragma omp parallel for schedule(static)
    for (Eigen::Index r = 0; r < m; ++r) {
      double s = 0;
      for (std::size_t t = S.row_ptr[static_cast<std::size_t>(r)]; t < S.row_ptr[static_cast<std::size_t>(r) + 1]; ++t)
        s += S.val[t] * p(S.col[t]);
      Ap(r) = s;
    }
    const double pAp = dot(p, Ap);
    if (!(pAp > 0)) break;
    const double alpha = rz / pAp;
    y += alpha * p;
    res -= alpha * Ap;
    z = inv_diag.cwiseProduct(res);
    const double rz_new = dot(res, z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
    ++it;
  }
  return it;
}

// Tangent basis of a unit vector.
void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const Eigen::Vector3d h = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  t1 = n.cross(h).normalized();
  t2 = n.cross(t1);
}

// The objective sum_e rho_e^2 at positions P + delta x D (D: fixed move directions) and
// normals Nc; per-row sums reduced in row order.
double joint_objective(const Points& P, const Points& D, const Points& Nc, const Neighbourhoods& nb,
                       const std::vector<char>& keep, double delta, const Eigen::VectorXd& x, Points& q,
                       std::vector<double>& row_f) {
  const Eigen::Index n = P.rows();
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) q.row(i) = P.row(i) + delta * x(i) * D.row(i);
#pragma omp parallel for schedule(dynamic, 512)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    double f = 0;
    for (std::size_t e = nb.offset[s]; e < nb.offset[s + 1]; ++e) {
      if (!keep[e]) continue;
      const Eigen::RowVector3d d = q.row(i) - q.row(nb.index[e]);
      const double a = d.dot(Nc.row(i));
      f += d.squaredNorm() * a * a;
    }
    row_f[s] = f;
  }
  double f = 0;
  for (double v : row_f) f += v;
  return f;
}

}  // namespace

GaussNewtonOutcome gauss_newton_refine(const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                                       const std::vector<char>& keep, const std::vector<std::uint8_t>& active,
                                       const std::vector<std::uint8_t>& free_normal, const RefinePointsParams& params,
                                       Eigen::VectorXd& x, Points& Nout) {
  GaussNewtonOutcome out;
  const Eigen::Index n = P.rows();
  if (nb.size() != static_cast<std::size_t>(n) || keep.size() != nb.index.size() || x.size() != n ||
      active.size() != static_cast<std::size_t>(n) || (!free_normal.empty() && free_normal.size() != active.size()))
    throw InvalidInputError("gauss_newton_refine: sizes do not match");
  GaussNewtonSystem S = build_system(nb, keep, active, free_normal);
  const auto m = static_cast<Eigen::Index>(S.nvar);
  Nout = N;
  Points q(n, 3), Ntrial(n, 3);
  std::vector<double> row_f(static_cast<std::size_t>(n), 0.0);
  double f = joint_objective(P, N, Nout, nb, keep, delta, x, q, row_f);
  out.objective_initial = out.objective_final = f;
  if (m == 0 || !(f > 0) || !std::isfinite(f)) return out;
  const std::size_t ne = nb.index.size();
  std::vector<double> rho(ne, 0.0);
  std::vector<std::array<double, 4>> J(ne);
  Points T1(n, 3), T2(n, 3);
  Eigen::VectorXd g(m), step, trial;
  for (int it = 0; it < params.gauss_newton_iterations; ++it) {
    // Residuals rho_e = |d| (d.n_i), d = q_i - q_j, q = p + delta x d0 (d0 = the input normal,
    // the fixed direction of motion), and their derivatives in x_i, x_j and, with a free normal
    // n_i = normalize(n_i + a t1 + b t2), in a and b at 0.
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      q.row(i) = P.row(i) + delta * x(i) * N.row(i);
      Eigen::Vector3d t1, t2;
      tangent_basis(Nout.row(i).transpose(), t1, t2);
      T1.row(i) = t1.transpose();
      T2.row(i) = t2.transpose();
    }
#pragma omp parallel for schedule(dynamic, 512)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Eigen::Vector3d ni = Nout.row(i).transpose(), di = N.row(i).transpose();
      for (std::size_t e = nb.offset[s]; e < nb.offset[s + 1]; ++e) {
        if (!keep[e]) continue;
        const int j = nb.index[e];
        const Eigen::Vector3d d = (q.row(i) - q.row(j)).transpose(), dj = N.row(j).transpose();
        const double L = d.norm(), r = d.dot(ni);
        if (!(L > 0)) {
          rho[e] = 0;
          J[e] = {0, 0, 0, 0};
          continue;
        }
        rho[e] = L * r;
        J[e] = {delta * (d.dot(di) * r / L + L * ni.dot(di)), -delta * (d.dot(dj) * r / L + L * ni.dot(dj)),
                L * d.dot(T1.row(i).transpose()), L * d.dot(T2.row(i).transpose())};
      }
    }
#pragma omp parallel for schedule(dynamic, 256)
    for (Eigen::Index w = 0; w < m; ++w) {
      const auto u = static_cast<std::size_t>(w);
      const std::size_t c0 = S.row_ptr[u], c1 = S.row_ptr[u + 1];
      for (std::size_t t = c0; t < c1; ++t) S.val[t] = 0;
      double gr = 0;
      for (std::size_t k = S.uses_ptr[u]; k < S.uses_ptr[u + 1]; ++k) {
        const auto [e, pos] = S.uses[k];
        const double Jw = J[e][static_cast<std::size_t>(pos)];
        gr += Jw * rho[e];
        for (int t = 0; t < 4; ++t) {
          const int c = S.evar[e][static_cast<std::size_t>(t)];
          if (c < 0) continue;
          const auto at = std::lower_bound(S.col.begin() + static_cast<std::ptrdiff_t>(c0),
                                           S.col.begin() + static_cast<std::ptrdiff_t>(c1), c);
          S.val[static_cast<std::size_t>(at - S.col.begin())] += Jw * J[e][static_cast<std::size_t>(t)];
        }
      }
      g(w) = -gr;
    }
    out.cg_iterations += conjugate_gradients(S, g, params.cg_iterations, params.cg_tolerance, step);
    // Backtracking line search on the true objective.
    double alpha = 1.0, f_new = f;
    bool accepted = false;
    for (int ls = 0; ls < 20; ++ls, alpha *= 0.5) {
      trial = x;
      Ntrial = Nout;
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto s = static_cast<std::size_t>(i);
        if (S.var_x[s] >= 0) trial(i) += alpha * step(S.var_x[s]);
        if (S.var_a[s] >= 0) {
          const Eigen::RowVector3d nn =
              Nout.row(i) + alpha * (step(S.var_a[s]) * T1.row(i) + step(S.var_a[s] + 1) * T2.row(i));
          Ntrial.row(i) = nn.normalized();
        }
      }
      f_new = joint_objective(P, N, Ntrial, nb, keep, delta, trial, q, row_f);
      if (std::isfinite(f_new) && f_new < f) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    x = trial;
    Nout = Ntrial;
    ++out.iterations;
    const double decrease = f - f_new;
    f = f_new;
    if (decrease <= params.relative_tolerance * (f + decrease)) break;
  }
  out.objective_final = f;
  return out;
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
    for (int ring = 0; ring < params.rings; ++ring) {
      std::vector<std::uint8_t> next = active;
      for (std::size_t i = 0; i < active.size(); ++i)
        if (active[i])
          for (const int* j = nb.begin(i); j != nb.end(i); ++j) next[static_cast<std::size_t>(*j)] = 1;
      active = std::move(next);
    }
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
  if (params.max_iterations > 0 && params.solver == RefineSolver::GaussNewton) {
    std::vector<std::uint8_t> act = active.empty() ? std::vector<std::uint8_t>(static_cast<std::size_t>(P.rows()), 1)
                                                   : active;
    std::vector<std::uint8_t> free_normal;
    if (params.free_normals) {
      free_normal = act;
      for (std::size_t i = 0; i < free_normal.size(); ++i)
        if (in_zone[i]) free_normal[i] = 0;
    }
    const GaussNewtonOutcome go =
        gauss_newton_refine(P, N, nb, delta, obj.kept(), act, free_normal, params, x, res.N);
    res.iterations = go.iterations;
    res.cg_iterations = go.cg_iterations;
    res.objective_final = go.objective_final;
  } else {
    const detail::LbfgsOutcome lo = detail::lbfgs_minimize(obj, x, f0, params.memory, params.relative_tolerance,
                                                           params.max_iterations, "refine_points");
    res.iterations = lo.iterations;
    res.objective_final = lo.objective_final;
  }
  res.P.resize(P.rows(), 3);
  res.eps.resize(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    res.P.row(i) = P.row(i) + delta * x(i) * N.row(i);
    res.eps[static_cast<std::size_t>(i)] = delta * x(i);
  }
  return res;
}

}  // namespace rfeps::pipeline
