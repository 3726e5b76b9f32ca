#include "pipeline/edge_zone.h"

#include "core/errors.h"
#include "pipeline/normal_regularization.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace rfeps::pipeline {

namespace {
constexpr double kPi = 3.14159265358979323846;

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::max(-1.0, std::min(1.0, a.dot(b)));
  return std::acos(c) * 180.0 / kPi;
}

// Normalized vector, or `fallback` when v vanishes.
Eigen::Vector3d unit_or(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double l = v.norm();
  return l > 1e-300 ? Eigen::Vector3d(v / l) : fallback;
}
}  // namespace

void EdgeZoneParams::validate() const {
  if (!(epsilon > 0) || !std::isfinite(epsilon)) throw InvalidInputError("edge_zone.epsilon must be > 0");
  if (!(angle_deg > 0 && angle_deg < 180)) throw InvalidInputError("edge_zone.angle_deg must be in (0,180)");
  if (!(cost_threshold >= 0) || !std::isfinite(cost_threshold))
    throw InvalidInputError("edge_zone.cost_threshold must be finite and >= 0");
  if (!(angle_deg < kCornerMaxAngleDeg))
    throw InvalidInputError("edge_zone.angle_deg must be below the corners' largest angle, 150");
}

double two_target_objective(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                            const std::vector<double>& lambda, const Eigen::Vector3d& n1,
                            const Eigen::Vector3d& n2) {
  double f = 0;
  for (std::size_t j = 0; j < normals.size(); ++j)
    f += weights[j] * (lambda[j] * (normals[j] - n1).squaredNorm() + (1 - lambda[j]) * (normals[j] - n2).squaredNorm());
  return f;
}

void two_means(const std::vector<Eigen::Vector3d>& normals, int max_iterations, Eigen::Vector3d& c1,
               Eigen::Vector3d& c2, std::vector<double>& assign) {
  const std::size_t k = normals.size();
  assign.assign(k, 1.0);
  if (k == 0) return;
  // Farthest-point seeding: c2 farthest from normals[0], c1 farthest from c2.
  std::size_t s2 = 0, s1 = 0;
  for (std::size_t j = 1; j < k; ++j)
    if (normals[j].dot(normals[0]) < normals[s2].dot(normals[0])) s2 = j;
  for (std::size_t j = 1; j < k; ++j)
    if (normals[j].dot(normals[s2]) < normals[s1].dot(normals[s2])) s1 = j;
  c1 = normals[s1];
  c2 = normals[s2];
  for (int it = 0; it < max_iterations; ++it) {
    bool changed = it == 0;
    Eigen::Vector3d m1 = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < k; ++j) {
      const double a = normals[j].dot(c1) >= normals[j].dot(c2) ? 1.0 : 0.0;
      if (a != assign[j]) changed = true;
      assign[j] = a;
      (a > 0 ? m1 : m2) += normals[j];
    }
    c1 = unit_or(m1, c1);
    c2 = unit_or(m2, c2);
    if (!changed) break;
  }
}

TwoTargetFit fit_two_targets(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                             int max_iterations) {
  const std::size_t k = normals.size();
  TwoTargetFit fit;
  fit.lambda.assign(k, 0.5);
  if (k == 0) return fit;
  fit.weight_sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  std::vector<double> assign;
  two_means(normals, max_iterations, fit.n1, fit.n2, assign);
  // lambda = 0.5 (paper); the first half-step below replaces it by the optimal lambda for the
  // 2-means targets.
  const double half = 0.5 * static_cast<double>(k);
  const std::size_t full = static_cast<std::size_t>(std::floor(half));
  const double frac = half - static_cast<double>(full);
  std::vector<std::size_t> order(k);
  std::vector<double> c(k);
  double prev = two_target_objective(normals, weights, fit.lambda, fit.n1, fit.n2);
  for (int it = 0; it < max_iterations; ++it) {
    // lambda-step: fractional knapsack with unit sizes and total k/2.
    for (std::size_t j = 0; j < k; ++j)
      c[j] = weights[j] * ((normals[j] - fit.n1).squaredNorm() - (normals[j] - fit.n2).squaredNorm());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return c[a] < c[b]; });
    for (std::size_t t = 0; t < k; ++t) fit.lambda[order[t]] = t < full ? 1.0 : (t == full ? frac : 0.0);
    // target-step: normalized weighted means.
    Eigen::Vector3d m1 = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < k; ++j) {
      m1 += weights[j] * fit.lambda[j] * normals[j];
      m2 += weights[j] * (1 - fit.lambda[j]) * normals[j];
    }
    fit.n1 = unit_or(m1, fit.n1);
    fit.n2 = unit_or(m2, fit.n2);
    const double f = two_target_objective(normals, weights, fit.lambda, fit.n1, fit.n2);
    fit.iterations = it + 1;
    const bool done = !(f < prev - 1e-14 * std::max(1.0, std::abs(prev)));
    prev = std::min(prev, f);
    if (done) break;
  }
  fit.objective = two_target_objective(normals, weights, fit.lambda, fit.n1, fit.n2);
  fit.angle_deg = angle_between_deg(fit.n1, fit.n2);
  return fit;
}

namespace {

// EdgeZoneParams::corner_targets: three targets explain the neighbourhood (Cost normalized like
// the two-target one) and are pairwise between angle_deg and corner_max_angle_deg apart.
bool corner_fit(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                const EdgeZoneParams& params, ThreeMeans& tm) {
  if (!spherical_three_means(normals, weights, kTargetIterations, tm)) return false;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = a + 1; b < 3; ++b) {
      const double ang = angle_between_deg(tm.target[a], tm.target[b]);
      if (!(ang > params.angle_deg && ang <= kCornerMaxAngleDeg)) return false;
    }
  double f = 0, w = 0;
  for (std::size_t j = 0; j < normals.size(); ++j) {
    f += weights[j] * (normals[j] - tm.target[static_cast<std::size_t>(tm.assign[j])]).squaredNorm();
    w += weights[j];
  }
  return (params.cost == EdgeZoneCost::WeightedMean ? f / w : f) <= params.cost_threshold;
}

// EdgeZoneParams::faces_meet: the distance from p to the line where the planes of the two targets
// meet, each plane through the weighted centroid of the points it explains; +infinity for
// parallel planes.
double distance_to_crease(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& pos,
                          const std::vector<double>& weights, const TwoTargetFit& fit) {
  Eigen::Vector3d c1 = Eigen::Vector3d::Zero(), c2 = Eigen::Vector3d::Zero();
  double w1 = 0, w2 = 0;
  for (std::size_t j = 0; j < pos.size(); ++j) {
    c1 += weights[j] * fit.lambda[j] * pos[j];
    c2 += weights[j] * (1 - fit.lambda[j]) * pos[j];
    w1 += weights[j] * fit.lambda[j];
    w2 += weights[j] * (1 - fit.lambda[j]);
  }
  if (!(w1 > 0 && w2 > 0)) return std::numeric_limits<double>::infinity();
  c1 /= w1;
  c2 /= w2;
  // The point x = p + a n1 + b n2 of the line nearest p: n1 . x = n1 . c1 and n2 . x = n2 . c2.
  const double c = fit.n1.dot(fit.n2), det = 1 - c * c;
  if (!(det > 1e-12)) return std::numeric_limits<double>::infinity();
  const double e1 = fit.n1.dot(c1 - p), e2 = fit.n2.dot(c2 - p);
  const double a = (e1 - c * e2) / det, b = (e2 - c * e1) / det;
  return std::sqrt(std::max(0.0, a * a + b * b + 2 * a * b * c));
}

}  // namespace

EdgeZoneResult edge_zone(const Points& P, const Points& N, const Neighbourhoods& nb, const EdgeZoneParams& params) {
  params.validate();
  const Eigen::Index n = P.rows();
  if (N.rows() != n || nb.size() != static_cast<std::size_t>(n))
    throw InvalidInputError("edge_zone: positions, normals and neighbourhoods differ in size");
  EdgeZoneResult res;
  res.in_zone.assign(static_cast<std::size_t>(n), 0);
  res.angle_deg.assign(static_cast<std::size_t>(n), 0.0);
  res.cost.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<char> thin(static_cast<std::size_t>(n), 0), corner(static_cast<std::size_t>(n), 0),
      sheets(static_cast<std::size_t>(n), 0);
#pragma omp parallel
  {
    std::vector<Eigen::Vector3d> normals, pos;
    std::vector<double> weights, assign;
    ThreeMeans tm;
#pragma omp for schedule(dynamic, 256)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      normals.clear();
      weights.clear();
      pos.clear();
      double ball = 0;  // the ball's radius: its farthest member (neighbourhoods are sorted)
      for (std::size_t e = nb.offset[s]; e < nb.offset[s + 1]; ++e) {
        const int j = nb.index[e];
        normals.push_back(N.row(j).transpose());
        pos.push_back((P.row(j) - P.row(i)).transpose());
        ball = std::max(ball, pos.back().norm());
        const double d2 = (P.row(i) - P.row(j)).squaredNorm();
        weights.push_back(1.0 / (d2 + params.epsilon));
      }
      double angle = 0, cost = 0;
      bool apart = false;  // faces_meet: the two targets' planes do not meet within the ball
      if (params.method == EdgeZoneMethod::Transport) {
        const TwoTargetFit fit = fit_two_targets(normals, weights, kTargetIterations);
        angle = fit.angle_deg;
        cost = params.cost == EdgeZoneCost::WeightedMean ? fit.objective / fit.weight_sum : fit.objective;
        apart = params.faces_meet && angle > params.angle_deg &&
                distance_to_crease(Eigen::Vector3d::Zero(), pos, weights, fit) > ball;
      } else {
        Eigen::Vector3d c1, c2;
        two_means(normals, kTargetIterations, c1, c2, assign);
        angle = angle_between_deg(c1, c2);
        double f = 0;
        for (std::size_t j = 0; j < normals.size(); ++j) f += (normals[j] - (assign[j] > 0 ? c1 : c2)).squaredNorm();
        cost = params.cost == EdgeZoneCost::WeightedMean ? f / static_cast<double>(normals.size()) : f;
      }
      res.angle_deg[s] = angle;
      res.cost[s] = cost;
      if (apart) {
        sheets[s] = 1;  // two sheets that face each other or away: a thin wall or a slot
      } else if (angle > params.angle_deg) {
        if (cost <= params.cost_threshold) {
          res.in_zone[s] = 1;  // situation 2
        } else if (params.corner_targets && params.method == EdgeZoneMethod::Transport &&
                 corner_fit(normals, weights, params, tm)) {
          res.in_zone[s] = 1;
          corner[s] = 1;
        } else {
          thin[s] = 1;  // situation 3
        }
      }
    }
  }
  for (std::size_t s = 0; s < res.in_zone.size(); ++s) {
    res.count += res.in_zone[s];
    res.thin += static_cast<std::size_t>(thin[s]);
    res.corner += static_cast<std::size_t>(corner[s]);
    res.sheets += static_cast<std::size_t>(sheets[s]);
  }
  return res;
}

}  // namespace rfeps::pipeline
