#include "pipeline/normal_regularization.h"

#include "pipeline/edge_zone.h"

#include "core/errors.h"
#include "core/knn.h"
#include "pipeline/pca_normals.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <limits>

namespace rfeps::pipeline {

void NormalRegularizationParams::validate() const {
  if (!(epsilon > 0) || !std::isfinite(epsilon))
    throw InvalidInputError("normal_regularization.epsilon must be > 0");
  if (!(support_radius >= 1) || !std::isfinite(support_radius))
    throw InvalidInputError("normal_regularization.support_radius must be finite and >= 1");
  if (!(curvature_f >= 0) || !std::isfinite(curvature_f))
    throw InvalidInputError("normal_regularization.curvature_f must be finite and >= 0");
}

bool spherical_three_means(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                           int max_iterations, ThreeMeans& out) {
  const std::size_t k = normals.size();
  std::size_t first = k;
  for (std::size_t j = 0; j < k; ++j)
    if (weights[j] > 0) {
      first = j;
      break;
    }
  if (first == k) return false;
  // Farthest-point seeding among the eligible normals: the first eligible one, the one farthest
  // from it, then the one farthest from both.
  std::array<Eigen::Vector3d, 3>& c = out.target;
  c[0] = normals[first];
  std::size_t s1 = first;
  for (std::size_t j = 0; j < k; ++j)
    if (weights[j] > 0 && normals[j].dot(c[0]) < normals[s1].dot(c[0])) s1 = j;
  c[1] = normals[s1];
  std::size_t s2 = first;
  double best = 2;
  for (std::size_t j = 0; j < k; ++j) {
    if (!(weights[j] > 0)) continue;
    const double near = std::max(normals[j].dot(c[0]), normals[j].dot(c[1]));
    if (near < best) {
      best = near;
      s2 = j;
    }
  }
  c[2] = normals[s2];
  std::vector<int>& assign = out.assign;
  assign.assign(k, -1);
  std::array<double, 3>& count = out.count;
  for (int it = 0; it < max_iterations; ++it) {
    bool changed = false;
    std::array<Eigen::Vector3d, 3> m;
    m.fill(Eigen::Vector3d::Zero());
    count.fill(0);
    for (std::size_t j = 0; j < k; ++j) {
      if (!(weights[j] > 0)) continue;
      int a = 0;
      for (int d = 1; d < 3; ++d)
        if (normals[j].dot(c[static_cast<std::size_t>(d)]) > normals[j].dot(c[static_cast<std::size_t>(a)])) a = d;
      if (a != assign[j]) changed = true;
      assign[j] = a;
      m[static_cast<std::size_t>(a)] += weights[j] * normals[j];
      count[static_cast<std::size_t>(a)] += 1;
    }
    for (std::size_t d = 0; d < 3; ++d) {
      const double l = m[d].norm();
      if (l > 1e-300) c[d] = m[d] / l;
    }
    if (!changed) break;
  }
  return true;
}

namespace {
// The target with the most entries (ties: the lowest index).
std::size_t most_significant(const ThreeMeans& tm) {
  std::size_t top = 0;
  for (std::size_t d = 1; d < 3; ++d)
    if (tm.count[d] > tm.count[top]) top = d;
  return top;
}
}  // namespace

bool most_significant_of_three(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights,
                               int max_iterations, Eigen::Vector3d& out) {
  ThreeMeans tm;
  if (!spherical_three_means(normals, weights, max_iterations, tm)) return false;
  out = tm.target[most_significant(tm)];
  return true;
}

NormalRegularizationResult regularize_normals(const Points& P, const Points& N, const Neighbourhoods& nb,
                                              const std::vector<std::uint8_t>& in_zone,
                                              const NormalRegularizationParams& params, double r) {
  params.validate();
  const Eigen::Index n = P.rows();
  if (N.rows() != n || nb.size() != static_cast<std::size_t>(n) || in_zone.size() != static_cast<std::size_t>(n))
    throw InvalidInputError("regularize_normals: positions, normals, labels and neighbourhoods differ in size");
  NormalRegularizationResult res;
  res.N = N;
  std::vector<char> changed(static_cast<std::size_t>(n), 0), unsupported(static_cast<std::size_t>(n), 0);
  const bool transport = params.method == RegularizationMethod::Transport;
  // support_radius (our deviation): the candidates of eq:three from a ball of support_radius x r.
  const double support = r > 0 && params.support_radius != 1.0 ? params.support_radius * r : 0.0;
  // curvature_f (our deviation): the quadric of the chosen target's off-edge points near p_i.
  const bool curved_targets = params.curvature_f > 0 && transport && r > 0;
  const double cos_member = std::cos(kCurvatureAngleDeg * 3.14159265358979323846 / 180.0);
  std::unique_ptr<KdTree> tree;
  if (support > 0 || curved_targets) tree = std::make_unique<KdTree>(P);
#pragma omp parallel
  {
    std::vector<Eigen::Vector3d> normals;
    std::vector<double> weights;
    std::vector<int> ids, all_ids, members;
    std::vector<double> all_d2;
    ThreeMeans tm;
#pragma omp for schedule(dynamic, 64)
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      if (!in_zone[s]) continue;
      normals.clear();
      weights.clear();
      // One query serves both balls (nearest first): the candidates are its points within
      // `support`, the curved-target fit takes its off-edge points within `reach`.
      const double reach = curved_targets ? std::max(support, kCurvatureRadius * r) : support;
      if (reach > 0) tree->radius(P.row(i).transpose(), reach, all_ids, all_d2);
      if (support > 0) {
        const auto within = static_cast<std::ptrdiff_t>(KdTree::count_within(all_d2, support));
        ids.assign(all_ids.begin(), all_ids.begin() + within);
      } else {
        ids.assign(nb.begin(s), nb.end(s));
      }
      for (const int j : ids) {
        normals.push_back(N.row(j).transpose());
        if (!transport) {
          weights.push_back(1.0);
        } else if (in_zone[static_cast<std::size_t>(j)]) {
          weights.push_back(0.0);  // lambda_j = 0 for p_j in F
        } else {
          weights.push_back(1.0 / ((P.row(i) - P.row(j)).squaredNorm() + params.epsilon));
        }
      }
      if (!spherical_three_means(normals, weights, kTargetIterations, tm)) {
        unsupported[s] = 1;
        continue;
      }
      std::size_t top = most_significant(tm);
      if (params.pick == TargetPick::Plane) {
        // The plane of each target through the weighted centroid of its neighbours.
        std::array<Eigen::Vector3d, 3> c;
        std::array<double, 3> w{};
        c.fill(Eigen::Vector3d::Zero());
        double total = 0;
        for (std::size_t e = 0; e < normals.size(); ++e) {
          const int a = tm.assign[e];
          if (a < 0) continue;
          const int j = ids[e];
          c[static_cast<std::size_t>(a)] += weights[e] * P.row(j).transpose();
          w[static_cast<std::size_t>(a)] += weights[e];
          total += 1;
        }
        const Eigen::Vector3d pi = P.row(i).transpose();
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t d = 0; d < 3; ++d) {
          if (!(w[d] > 0) || tm.count[d] < kPlaneMinFraction * total) continue;
          const double dist = std::abs((pi - c[d] / w[d]).dot(tm.target[d]));
          if (dist < best || (dist == best && tm.count[d] > tm.count[top])) {
            best = dist;
            top = d;
          }
        }
      }
      Eigen::Vector3d target = tm.target[top];
      if (curved_targets) {
        // curvature_f (our deviation): the chosen target's off-edge points fitted by a quadric
        // height field over the target's frame, its normal at p_i where it is significantly curved.
        members.clear();
        const std::size_t within = KdTree::count_within(all_d2, kCurvatureRadius * r);
        for (std::size_t e = 0; e < within; ++e)
          if (const int j = all_ids[e]; !in_zone[static_cast<std::size_t>(j)] && N.row(j).dot(target.transpose()) > cos_member)
            members.push_back(j);
        const HeightQuadric q =
            fit_height_quadric(P, members.data(), members.data() + members.size(), target, params.curvature_f);
        Eigen::Vector3d m;
        if (q.normal_at(P.row(i).transpose(), m)) target = m;
      }
      res.N.row(i) = target.transpose();
      changed[s] = 1;
    }
  }
  for (std::size_t s = 0; s < changed.size(); ++s) {
    res.changed += static_cast<std::size_t>(changed[s]);
    res.no_support += static_cast<std::size_t>(unsupported[s]);
  }
  return res;
}

}  // namespace rfeps::pipeline
