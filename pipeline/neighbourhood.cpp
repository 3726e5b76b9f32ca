#include "pipeline/neighbourhood.h"

#include "core/errors.h"
#include "core/spacing.h"
#include "pipeline/pca_normals.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <string>

namespace rfeps::pipeline {

void NeighbourhoodParams::validate() const {
  if (!(radius > 0) || !std::isfinite(radius))
    throw InvalidInputError("neighbourhood.radius must be > 0 (units of delta), got " + std::to_string(radius));
  if (spacing_k < 1) throw InvalidInputError("neighbourhood.spacing_k must be >= 1");
  if (!(noisy_radius >= 0) || !std::isfinite(noisy_radius))
    throw InvalidInputError("neighbourhood.noisy_radius must be >= 0 (units of delta; 0 = off), got " +
                            std::to_string(noisy_radius));
  if (!(noise_threshold >= 0) || !std::isfinite(noise_threshold))
    throw InvalidInputError("neighbourhood.noise_threshold must be >= 0, got " + std::to_string(noise_threshold));
  if (!(max_noise_ratio >= 0) || !std::isfinite(max_noise_ratio))
    throw InvalidInputError("neighbourhood.max_noise_ratio must be >= 0 (0 = off), got " + std::to_string(max_noise_ratio));
}

double estimate_noise_sigma(const Points& P, const Neighbourhoods& nb) {
  std::vector<double> v = ball_plane_variance(P, nb);
  // Balls of fewer than 3 points (NaN) and round-off values below 0 do not count.
  v.erase(std::remove_if(v.begin(), v.end(), [](double l) { return !(l >= 0); }), v.end());
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return std::sqrt(std::max(0.0, *mid));
}

NeighbourhoodResult build_neighbourhoods(const Points& P, const NeighbourhoodParams& params) {
  params.validate();
  const KdTree tree(P);
  NeighbourhoodResult res;
  res.delta = average_spacing(tree, params.spacing_k);
  res.radius = params.radius;
  res.r = params.radius * res.delta;
  res.nb = tree.radius_all(res.r, /*include_self=*/true);
  if (params.noisy_radius > 0) {
    res.noise_sigma = estimate_noise_sigma(P, res.nb);
    if (res.noise_sigma > params.noise_threshold * res.delta && params.noisy_radius != params.radius) {
      res.radius = params.noisy_radius;
      res.r = params.noisy_radius * res.delta;
      res.base_nb = std::move(res.nb);
      res.nb = tree.radius_all(res.r, /*include_self=*/true);
    }
  }
  const std::size_t min_points = kMinBallPoints;

  const std::size_t n = res.nb.size();
  std::vector<char> sparse(n, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (res.nb.count(i) < min_points) {
      sparse[i] = 1;
      ++count;
    }
  res.fallback_count = count;
  if (count == 0) return res;

  // Rebuild the CSR arrays with kNN rows for the sparse points (serial, deterministic).
  Neighbourhoods out;
  out.offset.assign(n + 1, 0);
  std::vector<int> idx;
  std::vector<double> d2;
  std::vector<std::vector<int>> knn_idx(n);
  std::vector<std::vector<double>> knn_d2(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!sparse[i]) continue;
    tree.knn(P.row(static_cast<Eigen::Index>(i)).transpose(), static_cast<int>(min_points), idx, d2);
    // Self first (duplicates may tie at distance 0).
    for (std::size_t k = 1; k < idx.size(); ++k)
      if (idx[k] == static_cast<int>(i)) {
        std::swap(idx[0], idx[k]);
        std::swap(d2[0], d2[k]);
      }
    knn_idx[i] = idx;
    knn_d2[i] = d2;
  }
  for (std::size_t i = 0; i < n; ++i)
    out.offset[i + 1] = out.offset[i] + (sparse[i] ? knn_idx[i].size() : res.nb.count(i));
  out.index.resize(out.offset.back());
  out.dist2.resize(out.offset.back());
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t o = out.offset[i];
    if (sparse[i]) {
      for (std::size_t k = 0; k < knn_idx[i].size(); ++k, ++o) {
        out.index[o] = knn_idx[i][k];
        out.dist2[o] = knn_d2[i][k];
      }
    } else {
      for (std::size_t e = res.nb.offset[i]; e < res.nb.offset[i + 1]; ++e, ++o) {
        out.index[o] = res.nb.index[e];
        out.dist2[o] = res.nb.dist2[e];
      }
    }
  }
  res.nb = std::move(out);
  return res;
}

ReverseEntries transpose_neighbourhoods(const Neighbourhoods& nb) {
  const std::size_t n = nb.size(), m = nb.index.size();
  ReverseEntries rev;
  rev.offset.assign(n + 1, 0);
  rev.entry.resize(m);
  // A counting sort by target over contiguous chunks of the entries, one per thread: chunk t's
  // entries of target j go after those of the chunks before it, each chunk in increasing e, so
  // every list is sorted by e whatever the thread count.
  const int threads = std::max(1, std::min(omp_get_max_threads(), static_cast<int>(m / 65536 + 1)));
  std::vector<std::vector<std::size_t>> at;
  std::size_t team = 1;  // the threads the region got (1 where it is nested in another one)
  const auto chunk = [&](int t) { return m * static_cast<std::size_t>(t) / team; };
#pragma omp parallel num_threads(threads)
  {
#pragma omp single
    {
      team = static_cast<std::size_t>(omp_get_num_threads());
      at.resize(team);
    }
    const int t = omp_get_thread_num();
    std::vector<std::size_t>& mine = at[static_cast<std::size_t>(t)];
    mine.assign(n, 0);
    for (std::size_t e = chunk(t); e < chunk(t + 1); ++e) ++mine[static_cast<std::size_t>(nb.index[e])];
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t j = 0; j < n; ++j) {
        std::size_t next = rev.offset[j];
        for (auto& c : at) {  // counts -> where each chunk starts writing target j
          const std::size_t k = c[j];
          c[j] = next;
          next += k;
        }
        rev.offset[j + 1] = next;
      }
    }
    for (std::size_t e = chunk(t); e < chunk(t + 1); ++e) rev.entry[mine[static_cast<std::size_t>(nb.index[e])]++] = e;
  }
  return rev;
}

std::vector<int> entry_rows(const Neighbourhoods& nb) {
  std::vector<int> rows(nb.index.size());
  for (std::size_t i = 0; i < nb.size(); ++i)
    for (std::size_t e = nb.offset[i]; e < nb.offset[i + 1]; ++e) rows[e] = static_cast<int>(i);
  return rows;
}

}  // namespace rfeps::pipeline
