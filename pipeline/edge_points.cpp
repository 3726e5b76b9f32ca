#include "pipeline/edge_points.h"

#include "core/errors.h"
#include "core/knn.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace rfeps::pipeline {

void EdgePointsParams::validate() const {
  if (!(mu > 0) || !std::isfinite(mu)) throw InvalidInputError("edge_points.mu must be finite and > 0");
  if (!(max_shift >= 0) || !std::isfinite(max_shift)) throw InvalidInputError("edge_points.max_shift must be >= 0 (units of the ball radius r; 0 = off)");
  if (min_other_side < 0) throw InvalidInputError("edge_points.min_other_side must be >= 0");
  if (!(fill_gap_length >= 0) || !std::isfinite(fill_gap_length))
    throw InvalidInputError("edge_points.fill_gap_length must be finite and >= 0 (units of delta; 0 = off)");
}

namespace {

// Solves A y = b for symmetric A (given by its 6 distinct entries) with the adjugate.
Eigen::Vector3d solve_sym3(double a00, double a01, double a02, double a11, double a12, double a22,
                           const Eigen::Vector3d& b) {
  const double c00 = a11 * a22 - a12 * a12;
  const double c01 = a02 * a12 - a01 * a22;
  const double c02 = a01 * a12 - a02 * a11;
  const double c11 = a00 * a22 - a02 * a02;
  const double c12 = a01 * a02 - a00 * a12;
  const double c22 = a00 * a11 - a01 * a01;
  const double det = a00 * c00 + a01 * c01 + a02 * c02;
  if (!(std::abs(det) > 0)) return Eigen::Vector3d::Zero();
  const double inv = 1.0 / det;
  return Eigen::Vector3d(c00 * b.x() + c01 * b.y() + c02 * b.z(), c01 * b.x() + c11 * b.y() + c12 * b.z(),
                         c02 * b.x() + c12 * b.y() + c22 * b.z()) *
         inv;
}

// Accumulates and solves equa:6 around p (relative coordinates for accuracy).
template <class Fn>
Eigen::Vector3d solve_around(const Eigen::Vector3d& p, std::size_t k, Fn&& get, double mu) {
  double a00 = mu, a01 = 0, a02 = 0, a11 = mu, a12 = 0, a22 = mu;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t t = 0; t < k; ++t) {
    Eigen::Vector3d pj, nj;
    get(t, pj, nj);
    a00 += nj.x() * nj.x();
    a01 += nj.x() * nj.y();
    a02 += nj.x() * nj.z();
    a11 += nj.y() * nj.y();
    a12 += nj.y() * nj.z();
    a22 += nj.z() * nj.z();
    b += nj * nj.dot(pj - p);
  }
  return p + solve_sym3(a00, a01, a02, a11, a12, a22, b);
}

}  // namespace

Eigen::Vector3d solve_edge_point(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& Pj,
                                 const std::vector<Eigen::Vector3d>& Nj, double mu) {
  if (Pj.size() != Nj.size()) throw InvalidInputError("solve_edge_point: positions and normals differ in size");
  if (!(mu > 0)) throw InvalidInputError("solve_edge_point: mu must be > 0");
  return solve_around(p, Pj.size(), [&](std::size_t t, Eigen::Vector3d& pj, Eigen::Vector3d& nj) {
    pj = Pj[t];
    nj = Nj[t];
  }, mu);
}

EdgePointsResult generate_edge_points(const Points& P, const Points& N, const Neighbourhoods& nb,
                                      const std::vector<std::uint8_t>& in_zone, double r,
                                      const EdgePointsParams& params) {
  params.validate();
  const Eigen::Index n = P.rows();
  if (N.rows() != n || nb.size() != static_cast<std::size_t>(n) || in_zone.size() != static_cast<std::size_t>(n))
    throw InvalidInputError("generate_edge_points: positions, normals, labels and neighbourhoods differ in size");
  std::vector<int> src;
  for (Eigen::Index i = 0; i < n; ++i)
    if (in_zone[static_cast<std::size_t>(i)]) src.push_back(static_cast<int>(i));
  const Eigen::Index m = static_cast<Eigen::Index>(src.size());
  Points Z(m, 3);
  std::vector<char> keep(src.size(), 1);
  const double max_shift = params.max_shift * r;
  const double cos_other = std::cos(kOtherSideAngleDeg * 3.14159265358979323846 / 180.0);
#pragma omp parallel for schedule(static)
  for (Eigen::Index t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(src[static_cast<std::size_t>(t)]);
    const Eigen::Vector3d p = P.row(static_cast<Eigen::Index>(i)).transpose();
    const int* first = nb.begin(i);
    const Eigen::Vector3d z = solve_around(p, nb.count(i), [&](std::size_t q, Eigen::Vector3d& pj, Eigen::Vector3d& nj) {
      pj = P.row(first[q]).transpose();
      nj = N.row(first[q]).transpose();
    }, params.mu);
    Z.row(t) = z.transpose();
    if (max_shift > 0 && (z - p).norm() > max_shift) keep[static_cast<std::size_t>(t)] = 0;
    if (params.min_other_side > 0) {
      int other = 0;
      for (const int* j = nb.begin(i); j != nb.end(i); ++j)
        other += N.row(*j).dot(N.row(static_cast<Eigen::Index>(i))) < cos_other;
      if (other < params.min_other_side) keep[static_cast<std::size_t>(t)] = 0;
    }
  }
  EdgePointsResult res;
  std::size_t kept = 0;
  for (char c : keep) kept += static_cast<std::size_t>(c);
  res.P.resize(static_cast<Eigen::Index>(kept), 3);
  res.N.resize(static_cast<Eigen::Index>(kept), 3);
  res.source.reserve(kept);
  Eigen::Index o = 0;
  for (std::size_t t = 0; t < src.size(); ++t) {
    if (!keep[t]) continue;
    res.P.row(o) = Z.row(static_cast<Eigen::Index>(t));
    res.N.row(o) = N.row(src[t]);
    res.source.push_back(src[t]);
    ++o;
  }
  res.dropped = src.size() - kept;
  return res;
}

void fill_edge_gaps(EdgePointsResult& ep, const Points& P, const Points& N, const Neighbourhoods& nb, double delta,
                    double r, const EdgePointsParams& params) {
  params.validate();
  ep.filled = 0;
  if (!(params.fill_gap_length > 0)) return;
  const Eigen::Index m = ep.P.rows();
  if (m < 2) return;
  if (ep.source.size() != static_cast<std::size_t>(m) || N.rows() != P.rows() ||
      nb.size() != static_cast<std::size_t>(P.rows()))
    throw InvalidInputError("fill_edge_gaps: edge points, sources, normals and neighbourhoods differ in size");
  // 1. Line directions.
  std::vector<Eigen::Vector3d> dir(static_cast<std::size_t>(m), Eigen::Vector3d::Zero());
  std::vector<char> line(static_cast<std::size_t>(m), 0);
  std::vector<double> resid(static_cast<std::size_t>(m), 0.0);
#pragma omp parallel for schedule(static)
  for (Eigen::Index t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(ep.source[static_cast<std::size_t>(t)]);
    const Eigen::Vector3d z = ep.P.row(t).transpose();
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    double rr = 0;  // squared distances of z_t from its source's neighbour planes
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
      const Eigen::Vector3d nj = N.row(*j).transpose();
      A.noalias() += nj * nj.transpose();
      const double e = (z - P.row(*j).transpose()).dot(nj);
      rr += e * e;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
    if (es.eigenvalues()(0) <= 0.1 * es.eigenvalues()(1) && es.eigenvalues()(1) > 0) {
      line[static_cast<std::size_t>(t)] = 1;
      dir[static_cast<std::size_t>(t)] = es.eigenvectors().col(0);
    }
    // The RMS residual per plane (of equa:6 at z_t), for the trust test below.
    resid[static_cast<std::size_t>(t)] = std::sqrt(rr / static_cast<double>(std::max<std::size_t>(1, nb.count(i))));
  }
  // Untrusted edge points (kFillResidualFactor) start no link; they may end one, like points
  // without a line direction, with the chord's direction at that end.
  std::vector<char> trusted(static_cast<std::size_t>(m), 1);
  {
    std::vector<double> v;
    for (Eigen::Index t = 0; t < m; ++t)
      if (line[static_cast<std::size_t>(t)]) v.push_back(resid[static_cast<std::size_t>(t)]);
    if (!v.empty()) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      const double limit = std::max(kFillResidualFactor * v[v.size() / 2], kFillResidualFloor * delta);
      for (std::size_t t = 0; t < trusted.size(); ++t) trusted[t] = resid[t] <= limit;
    }
  }
  // 2. Nearest linked edge point ahead and behind each line point.
  const KdTree etree(ep.P);
  const double L = params.fill_gap_length * delta, lateral = delta;
  const double cos_a = std::cos(kFillAngleDeg * 3.14159265358979323846 / 180.0);
  std::vector<std::pair<int, int>> link(2 * static_cast<std::size_t>(m), {-1, -1});
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (Eigen::Index t = 0; t < m; ++t) {
      const auto ut = static_cast<std::size_t>(t);
      if (!line[ut] || !trusted[ut]) continue;
      const Eigen::Vector3d zt = ep.P.row(t).transpose();
      const Eigen::Vector3d& dt = dir[ut];
      etree.radius(zt, L, idx, d2);
      int best[2] = {-1, -1};
      double best_d[2] = {0, 0};
      for (std::size_t q = 0; q < idx.size(); ++q) {
        const int f = idx[q];
        const auto uf = static_cast<std::size_t>(f);
        if (f == t) continue;
        const Eigen::Vector3d s = ep.P.row(f).transpose() - zt;
        const double D = std::sqrt(d2[q]);
        if (!(D > 0)) continue;
        const double along = s.dot(dt);
        if (std::abs(along) < cos_a * D) continue;
        // A point without a line direction (a corner, where three faces pull it) or an untrusted one
        // is a possible end.
        const double off_line = (s - along * dt).norm();
        if (line[uf] && trusted[uf] && (std::abs(s.dot(dir[uf])) < cos_a * D || std::abs(dt.dot(dir[uf])) < cos_a))
          continue;
        if (off_line > lateral) continue;
        const int side = along > 0 ? 0 : 1;
        if (best[side] < 0 || D < best_d[side]) {  // idx is sorted by distance: first wins ties
          best[side] = f;
          best_d[side] = D;
        }
      }
      for (int side = 0; side < 2; ++side)
        if (best[side] >= 0 && best_d[side] > 2 * kFillSpacing * delta)
          link[2 * ut + static_cast<std::size_t>(side)] = {std::min<int>(static_cast<int>(t), best[side]),
                                                           std::max<int>(static_cast<int>(t), best[side])};
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& l : link)
    if (l.first >= 0) pairs.push_back(l);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  // 3. Hermite fill, checked against the surface samples.
  const KdTree ptree(P);
  std::vector<std::vector<Eigen::Vector3d>> added(pairs.size());
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      const Eigen::Vector3d za = ep.P.row(a).transpose(), zb = ep.P.row(b).transpose();
      const Eigen::Vector3d s = zb - za;
      const double D = s.norm();
      // (An end without a line direction, or untrusted, gets the chord's: the curve is then
      // straight at that end.)
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      Eigen::Vector3d ta = line[ua] && trusted[ua] && std::abs(dir[ua].dot(s)) >= cos_a * D ? dir[ua] : s / D;
      Eigen::Vector3d tb = line[ub] && trusted[ub] && std::abs(dir[ub].dot(s)) >= cos_a * D ? dir[ub] : s / D;
      if (ta.dot(s) < 0) ta = -ta;
      if (tb.dot(s) < 0) tb = -tb;
      // (1e-9: a gap of exactly c spacings gets c - 1 points despite round-off)
      const int count = static_cast<int>(std::ceil(D / (kFillSpacing * delta) - 1e-9)) - 1;
      std::vector<Eigen::Vector3d> pts;
      bool ok = true;
      for (int c = 1; c <= count && ok; ++c) {
        const double u = static_cast<double>(c) / (count + 1), u2 = u * u, u3 = u2 * u;
        const Eigen::Vector3d x = (2 * u3 - 3 * u2 + 1) * za + (u3 - 2 * u2 + u) * D * ta +
                                  (-2 * u3 + 3 * u2) * zb + (u3 - u2) * D * tb;
        if (ptree.knn(x, 1, idx, d2) < 1 || d2[0] > r * r) ok = false;
        pts.push_back(x);
      }
      if (ok) added[k] = std::move(pts);
    }
  }
  std::size_t total = 0;
  for (const auto& v : added) total += v.size();
  if (total == 0) return;
  Points NP(m + static_cast<Eigen::Index>(total), 3), NN(m + static_cast<Eigen::Index>(total), 3);
  NP.topRows(m) = ep.P;
  NN.topRows(m) = ep.N;
  Eigen::Index o = m;
  ep.fill_far_source.assign(static_cast<std::size_t>(m), -1);
  ep.fill_step.assign(static_cast<std::size_t>(m), -1);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    const std::size_t cnt = added[k].size();
    // The middle point of an odd count goes to the end lower along the chord's dominant axis (not
    // to the lower index, which depends on the layout).
    const Eigen::Vector3d chord = ep.P.row(b) - ep.P.row(a);
    Eigen::Index axis = 0;
    chord.cwiseAbs().maxCoeff(&axis);
    const bool middle_to_a = chord(axis) > 0;
    for (std::size_t c = 0; c < cnt; ++c, ++o) {
      const bool near_a = 2 * (c + 1) < cnt + 1 || (2 * (c + 1) == cnt + 1 && middle_to_a);
      const int end = near_a ? a : b, far = near_a ? b : a;  // the nearer end
      NP.row(o) = added[k][c].transpose();
      NN.row(o) = ep.N.row(end);
      ep.source.push_back(ep.source[static_cast<std::size_t>(end)]);
      ep.fill_far_source.push_back(ep.source[static_cast<std::size_t>(far)]);
      ep.fill_step.push_back(static_cast<int>(near_a ? c + 1 : cnt - c));
    }
  }
  ep.P = std::move(NP);
  ep.N = std::move(NN);
  ep.filled = total;
}

EdgePointsResult edge_points_step(const Points& P, const Points& N, const Neighbourhoods& nb,
                                  const std::vector<std::uint8_t>& in_zone, double delta, double r,
                                  const EdgePointsParams& params) {
  EdgePointsResult ep = generate_edge_points(P, N, nb, in_zone, r, params);
  fill_edge_gaps(ep, P, N, nb, delta, r, params);
  return ep;
}

}  // namespace rfeps::pipeline
