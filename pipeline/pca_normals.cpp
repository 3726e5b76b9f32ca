#include "pipeline/pca_normals.h"

#include "core/errors.h"
#include "core/log.h"
#include "pipeline/neighbourhood.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace rfeps::pipeline {

Points pca_normals(const Points& P, const Neighbourhoods& nb) {
  std::vector<double> residual;
  return pca_normals(P, nb, residual);
}

Points sharp_pca_normals(const Points& P, const Neighbourhoods& nb) {
  std::vector<double> residual;
  const Points N0 = pca_normals(P, nb, residual);
  const Eigen::Index n = P.rows();
  Points N(n, 3);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    int best = static_cast<int>(i);
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) {
      const double rj = residual[static_cast<std::size_t>(*j)], rb = residual[static_cast<std::size_t>(best)];
      if (rj < rb || (rj == rb && *j < best)) best = *j;
    }
    N.row(i) = N0.row(best);
  }
  return N;
}

Points pca_normals(const Points& P, const Neighbourhoods& nb, std::vector<double>& residual) {
  const Eigen::Index n = P.rows();
  Points N(n, 3);
  residual.assign(static_cast<std::size_t>(n), 1.0);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const std::size_t k = nb.count(s);
    if (k < 3) {
      N.row(i) << 0, 0, 1;
      continue;
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) c += P.row(*j).transpose();
    c /= static_cast<double>(k);
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) {
      const Eigen::Vector3d d = P.row(*j).transpose() - c;
      C.noalias() += d * d.transpose();
    }
    // Scale to O(1) so the direct (closed-form) eigen solver keeps its accuracy.
    const double tr = C.trace();
    if (!(tr > 0)) {
      N.row(i) << 0, 0, 1;
      continue;
    }
    C /= tr;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    Eigen::Vector3d v = es.eigenvectors().col(0);
    // computeDirect loses accuracy when the two smallest eigenvalues are close; polish with
    // one iterative solve in that rare case.
    if (es.eigenvalues()(1) - es.eigenvalues()(0) < 1e-6) {
      es.compute(C);
      v = es.eigenvectors().col(0);
    }
    N.row(i) = v.normalized().transpose();
    residual[s] = std::max(0.0, es.eigenvalues()(0));  // C has unit trace
  }
  return N;
}

int orient_normals_mst(const Points& P, const Neighbourhoods& nb, Points& N) {
  const std::size_t n = nb.size();
  if (static_cast<std::size_t>(N.rows()) != n || static_cast<std::size_t>(P.rows()) != n)
    throw InvalidInputError("orient_normals_mst: P, N and the neighbourhoods differ in size");
  // Symmetric adjacency: the rows of nb plus their transpose (the kNN fallback is asymmetric).
  const ReverseEntries rev = transpose_neighbourhoods(nb);
  std::vector<int> row_of(nb.index.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = nb.offset[i]; e < nb.offset[i + 1]; ++e) row_of[e] = static_cast<int>(i);

  std::vector<char> done(n, 0);
  std::vector<int> component(n, -1);
  int components = 0;
  using Item = std::pair<double, std::pair<int, int>>;  // (weight, (node, parent))
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;

  // Components by BFS first, so each can be seeded at its own topmost point.
  std::vector<int> stack;
  std::vector<std::vector<int>> members;
  for (std::size_t s = 0; s < n; ++s) {
    if (component[s] >= 0) continue;
    members.emplace_back();
    component[s] = components;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      members.back().push_back(u);
      const auto us = static_cast<std::size_t>(u);
      for (std::size_t e = nb.offset[us]; e < nb.offset[us + 1]; ++e) {
        const int v = nb.index[e];
        if (component[static_cast<std::size_t>(v)] < 0) {
          component[static_cast<std::size_t>(v)] = components;
          stack.push_back(v);
        }
      }
      for (std::size_t t = rev.offset[us]; t < rev.offset[us + 1]; ++t) {
        const int v = row_of[rev.entry[t]];
        if (component[static_cast<std::size_t>(v)] < 0) {
          component[static_cast<std::size_t>(v)] = components;
          stack.push_back(v);
        }
      }
    }
    ++components;
  }

  for (const auto& m : members) {
    // Seed: the topmost point (ties: lowest index); its normal points away from the centroid.
    int seed = m.front();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int u : m) {
      c += P.row(u).transpose();
      if (P(u, 2) > P(seed, 2) || (P(u, 2) == P(seed, 2) && u < seed)) seed = u;
    }
    c /= static_cast<double>(m.size());
    Eigen::Vector3d out = P.row(seed).transpose() - c;
    if (out.squaredNorm() == 0) out = Eigen::Vector3d::UnitZ();
    if (N.row(seed).dot(out.transpose()) < 0) N.row(seed) *= -1.0;


    heap.push({0.0, {seed, seed}});
    while (!heap.empty()) {
      const Item it = heap.top();
      heap.pop();
      const int u = it.second.first, parent = it.second.second;
      const auto us = static_cast<std::size_t>(u);
      if (done[us]) continue;
      done[us] = 1;
      if (u != parent && N.row(u).dot(N.row(parent)) < 0) N.row(u) *= -1.0;
      auto relax = [&](int v) {
        if (done[static_cast<std::size_t>(v)]) return;
        const double w = 1.0 - std::abs(N.row(u).dot(N.row(v)));
        heap.push({w, {v, u}});
      };
      for (std::size_t e = nb.offset[us]; e < nb.offset[us + 1]; ++e) relax(nb.index[e]);
      for (std::size_t t = rev.offset[us]; t < rev.offset[us + 1]; ++t) relax(row_of[rev.entry[t]]);
    }
    // The seed's own normal may be unreliable (the topmost point of a noisy sample is often an
    // outlier with a meaningless PCA plane). Outward normals of a closed surface sampled
    // uniformly satisfy sum_i n_i . (p_i - c) ~ 3 volume / area density > 0 (divergence theorem):
    // flip the component when the sum is negative.
    double flux = 0;
    for (int u : m) flux += N.row(u).dot(P.row(u) - c.transpose());
    if (flux < 0)
      for (int u : m) N.row(u) *= -1.0;
    log_debug("orient_normals_mst: component of ", m.size(), " points, flux ", flux);
  }
  return components;
}

void orient_normals_like(const Points& reference, Points& N) {
  if (reference.rows() != N.rows())
    throw InvalidInputError("orient_normals_like: the input normals (" + std::to_string(reference.rows()) +
                            " rows) do not match the points (" + std::to_string(N.rows()) + ")");
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < N.rows(); ++i)
    if (N.row(i).dot(reference.row(i)) < 0) N.row(i) *= -1.0;
}

}  // namespace rfeps::pipeline
