#include "pipeline/denoise.h"

#include "core/errors.h"
#include "core/log.h"
#include "pipeline/neighbourhood.h"

#include "pipeline/lbfgs_minimize.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace rfeps::pipeline {

namespace {
// |n_i . n_j| >= this keeps p_j in M_i (filter_angle_deg).
double filter_cosine(const DenoiseParams& p) { return std::cos(p.filter_angle_deg * M_PI / 180.0); }
}  // namespace

void DenoiseParams::validate() const {
  if (!(xi >= 0) || !std::isfinite(xi)) throw InvalidInputError("denoise.xi must be finite and >= 0");
  if (max_iterations < 0) throw InvalidInputError("denoise.max_iterations must be >= 0");
  if (!(filter_angle_deg >= 0 && filter_angle_deg < 90))
    throw InvalidInputError("denoise.filter_angle_deg must be in [0, 90)");
  if (!(max_offset_noise >= 0) || !std::isfinite(max_offset_noise))
    throw InvalidInputError("denoise.max_offset_noise must be finite and >= 0");
  if (!(sharp_curvature_f >= 0) || !std::isfinite(sharp_curvature_f))
    throw InvalidInputError("denoise.sharp_curvature_f must be finite and >= 0");
}

DenoiseObjective::DenoiseObjective(const Points& P, const Neighbourhoods& nb, double delta,
                                   const DenoiseParams& params, const Points* filter_normals,
                                   const std::vector<std::uint8_t>* two_sheets)
    : P_(P), nb_(nb), delta_(delta), params_(params) {
  if (nb.size() != static_cast<std::size_t>(P.rows()))
    throw InvalidInputError("denoise: the neighbourhoods do not match the points");
  if (!(delta > 0)) throw InvalidInputError("denoise: delta must be > 0");
  const Eigen::Index n = P.rows();
  // q_ is kept relative to the centroid: the gather below forms sum A_i q_i - (sum A_i) q_j,
  // whose cancellation grows with |q| / delta.
  origin_ = n > 0 ? Eigen::RowVector3d(P.colwise().mean()) : Eigen::RowVector3d::Zero();
  n_.resize(n, 3);
  q_.resize(n, 3);
  gq_own_.resize(n, 3);
  gn_.resize(n, 3);
  trig_.resize(n, 4);
  amat_.resize(n, 9);
  f_.resize(static_cast<std::size_t>(n));
  keep_.assign(nb.index.size(), 1);
  kept_.resize(static_cast<std::size_t>(n));
  if (params.filter_angle_deg > 0) {
    Points own;
    if (!filter_normals) own = sharp_pca_normals(P, nb);
    const Points& S = filter_normals ? *filter_normals : own;
    if (S.rows() != n) throw InvalidInputError("denoise: one filter normal per point is needed");
    if (two_sheets && two_sheets->size() != static_cast<std::size_t>(n))
      throw InvalidInputError("denoise: one two-sheet flag per point is needed");
    const double c = filter_cosine(params);
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      for (std::size_t e = nb.offset[s]; e < nb.offset[s + 1]; ++e) {
        const int j = nb.index[e];
        const double d = S.row(i).dot(S.row(j));
        const bool oriented = two_sheets && ((*two_sheets)[s] || (*two_sheets)[static_cast<std::size_t>(j)]);
        keep_[e] = (oriented ? d : std::abs(d)) >= c ? 1 : 0;
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    double k = 0;
    for (std::size_t e = nb.offset[s]; e < nb.offset[s + 1]; ++e) k += keep_[e];
    kept_[s] = k;
  }
  // The owners of the kept entries naming each point, in the order of the transposed
  // neighbourhoods (fixed: the gradient's gather does not depend on the thread count).
  const ReverseEntries kept =
      filter_reverse_entries(transpose_neighbourhoods(nb), [&](std::size_t e) { return keep_[e] != 0; });
  const std::vector<int> row = entry_rows(nb);
  rev_offset_ = kept.offset;
  rev_owner_.resize(kept.entry.size());
  for (std::size_t t = 0; t < kept.entry.size(); ++t) rev_owner_[t] = row[kept.entry[t]];
}

Eigen::VectorXd DenoiseObjective::initial_x(const Points& N) const {
  Eigen::VectorXd x(3 * N.rows());
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double z = std::max(-1.0, std::min(1.0, N(i, 2)));
    x(3 * i) = 0;
    x(3 * i + 1) = std::acos(z);
    x(3 * i + 2) = std::atan2(N(i, 1), N(i, 0));
  }
  return x;
}

void DenoiseObjective::decode(const Eigen::VectorXd& x, Points& P_out, Points& N_out) const {
  const Eigen::Index n = P_.rows();
  P_out.resize(n, 3);
  N_out.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x(3 * i + 1), v = x(3 * i + 2);
    const Eigen::RowVector3d nn(std::sin(u) * std::cos(v), std::sin(u) * std::sin(v), std::cos(u));
    N_out.row(i) = nn;
    P_out.row(i) = P_.row(i) + delta_ * x(3 * i) * nn;
  }
}

// Gradient derivation (f_i = c_i ||g_i||^2, g_i = M_i n_i = C_i n_i with C_i = sum_j d_ij d_ij^T
// over the kept entries, d_ij = q_i - q_j, q_i = p_i + delta x_i n_i):
//   df_i = 2 c_i sum_j dd_ij . (b_ij n_i + a_ij g_i) + 2 c_i dn_i . (C_i g_i),
// with a_ij = d_ij . n_i, b_ij = d_ij . g_i and dd_ij = dq_i - dq_j. The vector of entry (i, j),
// 2 c_i (b_ij n_i + a_ij g_i) = A_i d_ij with the symmetric A_i = 2 c_i (n_i g_i^T + g_i n_i^T),
// is added to point i (A_i sum_j d_ij) and subtracted from point j; point j gathers the A_i and
// A_i q_i of the points naming it (A_i (q_i - q_j) summed = sum A_i q_i - (sum A_i) q_j), through
// the transposed neighbourhoods in a fixed order, so the result does not depend on the number
// of threads. Per point i that is one pass over its neighbours and 9 numbers stored, instead of
// 3 numbers per neighbourhood entry.
double DenoiseObjective::operator()(const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  const Eigen::Index n = P_.rows();
  const bool paper = params_.scaling == DenoiseScaling::Paper;
  const double d2 = delta_ * delta_;
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x(3 * i + 1), v = x(3 * i + 2);
    const double su = std::sin(u), cu = std::cos(u), sv = std::sin(v), cv = std::cos(v);
    trig_(i, 0) = su;
    trig_(i, 1) = cu;
    trig_(i, 2) = sv;
    trig_(i, 3) = cv;
    n_(i, 0) = su * cv;
    n_(i, 1) = su * sv;
    n_(i, 2) = cu;
    const double e = delta_ * x(3 * i);
    for (int c = 0; c < 3; ++c) q_(i, c) = (P_(i, c) - origin_(c)) + e * n_(i, c);
  }
#pragma omp parallel for schedule(dynamic, 512)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const std::size_t b0 = nb_.offset[s], b1 = nb_.offset[s + 1];
    const double qx = q_(i, 0), qy = q_(i, 1), qz = q_(i, 2);
    const double nx = n_(i, 0), ny = n_(i, 1), nz = n_(i, 2);
    double cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0, sx = 0, sy = 0, sz = 0, gx = 0, gy = 0, gz = 0;
    for (std::size_t e = b0; e < b1; ++e) {
      if (!keep_[e]) continue;
      const auto j = static_cast<Eigen::Index>(nb_.index[e]);
      const double dx = qx - q_(j, 0), dy = qy - q_(j, 1), dz = qz - q_(j, 2);
      cxx += dx * dx;
      cxy += dx * dy;
      cxz += dx * dz;
      cyy += dy * dy;
      cyz += dy * dz;
      czz += dz * dz;
      sx += dx;
      sy += dy;
      sz += dz;
      const double a = dx * nx + dy * ny + dz * nz;  // g_i summed term by term: C_i n_i would lose
      gx += a * dx;                                  // the digits of a ~ 0 on clean planes
      gy += a * dy;
      gz += a * dz;
    }
    Eigen::Matrix3d C;
    C << cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz;
    const Eigen::Vector3d ni = n_.row(i).transpose();
    const Eigen::Vector3d g(gx, gy, gz);
    const double k = std::max(1.0, kept_[s]);
    const double c = paper ? 1.0 : 1.0 / (k * k * d2 * d2);
    f_[s] = c * g.squaredNorm();
    if (!grad) continue;
    const Eigen::Matrix3d A = 2.0 * c * (ni * g.transpose() + g * ni.transpose());
    const Eigen::Vector3d qi(qx, qy, qz), Aq = A * qi;
    amat_.row(i) << A(0, 0), A(0, 1), A(0, 2), A(1, 1), A(1, 2), A(2, 2), Aq.x(), Aq.y(), Aq.z();
    gq_own_.row(i) = (A * Eigen::Vector3d(sx, sy, sz)).transpose();
    gn_.row(i) = (2.0 * c * (C * g)).transpose();
  }
  double f = 0;
  for (double v : f_) f += v;
  const double reg_scale = paper ? params_.xi * d2 : params_.xi;  // xi eps^2 with eps = delta x
  for (Eigen::Index i = 0; i < n; ++i) f += reg_scale * x(3 * i) * x(3 * i);
  if (!grad) return f;

  grad->resize(3 * n);
#pragma omp parallel for schedule(static)
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto s = static_cast<std::size_t>(j);
    Eigen::Matrix<double, 9, 1> sum = Eigen::Matrix<double, 9, 1>::Zero();
    for (std::size_t t = rev_offset_[s]; t < rev_offset_[s + 1]; ++t) sum += amat_.row(rev_owner_[t]).transpose();
    Eigen::Matrix3d As;
    As << sum(0), sum(1), sum(2), sum(1), sum(3), sum(4), sum(2), sum(4), sum(5);
    const Eigen::Vector3d qj = q_.row(j).transpose();
    const Eigen::Vector3d gq = gq_own_.row(j).transpose() - sum.tail<3>() + As * qj;
    const Eigen::Vector3d nj = n_.row(j).transpose();
    const double eps = delta_ * x(3 * j);
    const Eigen::Vector3d gn = gn_.row(j).transpose() + eps * gq;
    const double su = trig_(j, 0), cu = trig_(j, 1), sv = trig_(j, 2), cv = trig_(j, 3);
    const Eigen::Vector3d dndu(cu * cv, cu * sv, -su), dndv(-su * sv, su * cv, 0.0);
    (*grad)(3 * j) = delta_ * gq.dot(nj) + 2.0 * reg_scale * x(3 * j);
    (*grad)(3 * j + 1) = gn.dot(dndu);
    (*grad)(3 * j + 2) = gn.dot(dndv);
  }
  return f;
}

namespace {

// Minimizes `obj` from x with the L-BFGS driver shared with step 4 (lbfgs_minimize.h); f0
// receives the objective at the start.
detail::LbfgsOutcome minimize(DenoiseObjective& obj, Eigen::VectorXd& x, const DenoiseParams& p, double& f0) {
  Eigen::VectorXd g;
  f0 = obj(x, &g);
  return detail::lbfgs_minimize(obj, x, f0, p.max_iterations, "denoise");
}

}  // namespace

DenoiseResult denoise(const Points& P, const Neighbourhoods& nb, double delta, const DenoiseParams& params,
                      const Points& input_normals, double noise_sigma, const Neighbourhoods* orientation_nb) {
  params.validate();
  if (nb.size() != static_cast<std::size_t>(P.rows()))
    throw InvalidInputError("denoise: the neighbourhoods do not match the points");
  DenoiseResult res;
  Points N = pca_normals(P, nb);
  const bool patches = params.orientation == NormalOrientation::Patches;
  if (params.orientation == NormalOrientation::InputNormals) {
    if (input_normals.rows() != P.rows())
      throw InvalidInputError("denoise.orientation = input_normals needs one input normal per point");
    orient_normals_like(input_normals, N);
    res.components = 0;
  } else if (!patches) {
    res.components = orient_normals_mst(P, orientation_nb ? *orientation_nb : nb, N);
  }
  // (eq:denoise_init is even in each n_i: the Patches orientation is applied afterwards, to the
  // less noisy denoised points.)

  // filter_angle_deg (our deviation): start from the sharp normals, oriented like the PCA ones,
  // which also decide which neighbours enter M_i (the test uses |n_i . n_j|, so their
  // orientation does not matter).
  if (params.filter_angle_deg > 0) {
    Points sharp = sharp_pca_normals(P, nb);
    {
      DenoiseParams first = params;
      first.filter_angle_deg = 0;
      // The first run needs no orientation (only |n . n'| is used below): it starts from the
      // (oriented or not) PCA normals N and gives the sharp normals of its denoised points.
      DenoiseObjective o1(P, nb, delta, first);
      Eigen::VectorXd x1 = o1.initial_x(N);
      double f1 = 0;
      minimize(o1, x1, first, f1);
      Points P1, N1;
      o1.decode(x1, P1, N1);
      const Points D = sharp_pca_normals(P1, nb);
      // Each point keeps its input sharp normal where the first run agrees with it within the
      // filter angle (exact on clean faces), and takes the first run's normal elsewhere (noise).
      const double c = filter_cosine(params);
      for (Eigen::Index i = 0; i < P.rows(); ++i)
        if (std::abs(sharp.row(i).dot(D.row(i))) < c) sharp.row(i) = D.row(i);
    }
    if (!patches) orient_normals_like(N, sharp);  // (Patches orients after the optimization)
    N = std::move(sharp);
  }
  // (The objective reads the filter normals in its constructor only.)
  DenoiseObjective obj(P, nb, delta, params, params.filter_angle_deg > 0 ? &N : nullptr);
  Eigen::VectorXd x = obj.initial_x(N);
  const detail::LbfgsOutcome lo = minimize(obj, x, params, res.objective_initial);
  res.iterations = lo.iterations;
  res.objective_final = lo.objective_final;
  obj.decode(x, res.P, res.N);
  if (patches) {
    // Orients the optimized normals like the oriented sharp normals of the denoised points; those
    // replace them with sharp_normals. The offsets follow their normal's sign.
    const Points decoded = res.N;
    PatchOrientationResult po =
        orient_normals_patches(res.P, orientation_nb ? *orientation_nb : nb, res.N, params.patch_orientation, delta, &P);
    res.components = po.components;
    res.patches = po.patches;
    res.parity = po.parity;
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (res.N.row(i).dot(decoded.row(i)) < 0) x(3 * i) = -x(3 * i);
    if (params.sharp_normals) {
      // The sharp normals of nb, oriented like po.reference: those are of the orientation's balls
      // (orientation_nb) and not corrected for curvature.
      if (orientation_nb || params.sharp_curvature_f > 0) {
        Points S = sharp_pca_normals(res.P, nb, params.sharp_curvature_f);
        orient_normals_like(po.reference, S);
        res.N = std::move(S);
      } else {
        res.N = std::move(po.reference);
      }
    }
    if (params.side_aware && params.filter_angle_deg > 0 && params.max_iterations > 0) {
      // side_aware (our deviation): the same solve again from the input positions, with the
      // first solve's filter normals N signed like the oriented result and, between two points of
      // two-sheet regions, the test on oriented normals, so that the sheets of a thin wall stay
      // apart. Without such points the first solve stands.
      Points F = N;
      orient_normals_like(res.N, F);
      const bool opposite = std::find(po.two_sheets.begin(), po.two_sheets.end(), 1) != po.two_sheets.end();
      if (opposite) {
        DenoiseObjective o2(P, nb, delta, params, &F, &po.two_sheets);
        x = o2.initial_x(F);
        double f2 = 0;
        const detail::LbfgsOutcome lo2 = minimize(o2, x, params, f2);
        res.iterations += lo2.iterations;
        res.objective_final = lo2.objective_final;
        Points N2;
        o2.decode(x, res.P, N2);
        for (Eigen::Index i = 0; i < P.rows(); ++i)
          if (N2.row(i).dot(F.row(i)) < 0) x(3 * i) = -x(3 * i);  // offsets follow the normals' sign
        if (params.sharp_normals) {
          Points S2 = sharp_pca_normals(res.P, nb, params.sharp_curvature_f);
          orient_normals_like(res.N, S2);
          res.N = std::move(S2);
        } else {
          orient_normals_like(F, N2);
          res.N = std::move(N2);
        }
      }
    }
  } else {
    // A line-search step in (u, v) may land on -n_i: keep the orientation of the initial
    // (consistently oriented) normals.
    orient_normals_like(N, res.N);
    if (params.sharp_normals) {
      Points S = sharp_pca_normals(res.P, nb, params.sharp_curvature_f);
      orient_normals_like(res.N, S);
      res.N = std::move(S);
    }
  }
  if (params.max_offset_noise > 0) {
    // max_offset_noise (our deviation): no point moves farther than the noise could have moved it.
    // Applied after the orientation, which works on the uncapped denoised points (measured: on the
    // clean 50K wedge150 capping first leaves 0.54 of the normals agreeing in sign with the GT's,
    // 0.96 without the cap).
    res.noise_sigma = noise_sigma >= 0 ? noise_sigma : estimate_noise_sigma(P, nb);
    const double cap = params.max_offset_noise * res.noise_sigma / delta;  // x holds eps / delta
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      double& e = x(3 * i);
      if (!(std::abs(e) > cap)) continue;
      res.P.row(i) = P.row(i) + (res.P.row(i) - P.row(i)) * (cap / std::abs(e));
      e = std::copysign(cap, e);
      ++res.offsets_capped;
    }
    if (res.offsets_capped > 0 && params.sharp_normals) {
      Points S = sharp_pca_normals(res.P, nb, params.sharp_curvature_f);
      orient_normals_like(res.N, S);
      res.N = std::move(S);
    }
  }
  res.eps.resize(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) res.eps[static_cast<std::size_t>(i)] = delta * x(3 * i);
  return res;
}

DenoiseResult denoise(const Points& P, const NeighbourhoodResult& nbr, const DenoiseParams& params,
                      const Points& input_normals) {
  return denoise(P, nbr.nb, nbr.delta, params, input_normals, nbr.noise_sigma,
                 nbr.base_nb.size() > 0 ? &nbr.base_nb : nullptr);
}

}  // namespace rfeps::pipeline
