#include "pipeline/orient_normals.h"

#include "core/errors.h"
#include "core/log.h"
#include "core/spacing.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/pca_normals.h"
#include "pipeline/ray_parity.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <utility>
#include <vector>

namespace rfeps::pipeline {

int orient_normals_mst(const Points& P, const Neighbourhoods& nb, Points& N) {
  const std::size_t n = nb.size();
  if (static_cast<std::size_t>(N.rows()) != n || static_cast<std::size_t>(P.rows()) != n)
    throw InvalidInputError("orient_normals_mst: P, N and the neighbourhoods differ in size");
  // Symmetric adjacency: the rows of nb plus their transpose (the kNN fallback is asymmetric).
  const ReverseEntries rev = transpose_neighbourhoods(nb);
  const std::vector<int> row_of = entry_rows(nb);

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

namespace {

// orient_normals_patches' constants (the Patches orientation, rfeps-consolidation-3 and later;
// measured on 50K samples, seed 1, flipped fraction of the step-1 normals, n . g < -0.5):
// region growing joins neighbours whose normal lines differ by at most kSmoothAngleDeg and whose
// line is within kPatchAngleDeg of the patch seed's, so that a patch cannot creep around a crease
// through a band of blended normals;
constexpr double kSmoothAngleDeg = 10.0;
constexpr double kPatchAngleDeg = 20.0;
// a point joins only when min(kMinSupport, patch size) members are linked to it: across a thin
// wall (~4-5 delta at 0.5% noise) single pairs with parallel normal lines joined both sides into
// one patch, one of them inward (support 1 -> 3, agglomerative: CGAL `part` at 0.5% 0.219 ->
// 0.0045, at 1% 0.21 -> 0.047; fandisk 0.033 -> 0.0012 and 0.052 -> 0.0092; 4 gave the same, 6
// was worse on `part` at 1%, 0.135);
constexpr int kMinSupport = 3;
// neighbours in different patches whose normal lines differ by more than kCreaseAngleDeg, or by
// kCreaseNoiseFactor x the noise angle (the median angle between the lines of a point's own ball
// and of its best ball) where that is larger, vote by the convexity rule (at a smooth seam the
// sides' mean normals differ by about the noise spread: up to ~30 degrees on the 1%-noise
// sphere), between patches of at least kMinCreasePatchPoints points (smaller patches are noise
// fragments whose mean normals and convexity votes are unreliable);
constexpr double kCreaseAngleDeg = 10.0;
constexpr double kCreaseNoiseFactor = 2.0;
constexpr std::size_t kMinCreasePatchPoints = 30;
// and the patch signs come from a greedy agglomeration of the votes (a maximum spanning tree took
// the single strongest link between two groups, which can be one wrong vote of a mixed patch:
// `part` at 0.5% 0.215 with it, 0.0045 agglomerative; at 1% 0.071 -> 0.047).

// A pair of adjacent patches a < b with its summed vote v (> 0: same orientation).
struct PatchEdge {
  int a, b;
  double v;
};

// Step 3: greedy signed agglomeration. Every patch starts as a cluster;
// repeatedly the two adjacent clusters with the largest |summed vote between them| merge, the
// smaller one flipped when that sum is negative, and the votes of its other neighbours are added
// (with its sign) to the merged cluster's. A single wrong vote between two large clusters is
// thus outvoted by all the other pairs between them, where a spanning tree may take it as the
// one link between two faces. Deterministic (ties: lower cluster ids first). Fills `components`
// (the members of each final cluster, largest patch first as in `patch_order`).
std::vector<double> agglomerative_signs(const std::vector<PatchEdge>& edges, const std::vector<int>& patch_order,
                                        const std::vector<std::size_t>& patch_size,
                                        std::vector<std::vector<int>>& components) {
  const std::size_t np = patch_size.size();
  std::vector<double> sign(np, 1.0);  // relative to the cluster's frame
  std::vector<std::vector<int>> members(np);
  std::vector<std::size_t> weight(patch_size);
  std::vector<std::map<int, double>> adj(np);
  for (std::size_t k = 0; k < np; ++k) members[k].assign(1, static_cast<int>(k));
  for (const PatchEdge& e : edges) {
    adj[static_cast<std::size_t>(e.a)][e.b] += e.v;
    adj[static_cast<std::size_t>(e.b)][e.a] += e.v;
  }
  // (|v|, (-a, -b)) with a < b: largest first, then the lowest ids.
  using Item = std::pair<double, std::pair<int, int>>;
  std::priority_queue<Item> heap;
  for (std::size_t a = 0; a < np; ++a)
    for (const auto& [b, v] : adj[a])
      if (static_cast<int>(a) < b) heap.push({std::abs(v), {-static_cast<int>(a), -b}});
  std::vector<char> alive(np, 1);
  while (!heap.empty()) {
    const Item it = heap.top();
    heap.pop();
    int a = -it.second.first, b = -it.second.second;
    if (!alive[static_cast<std::size_t>(a)] || !alive[static_cast<std::size_t>(b)]) continue;
    const auto found = adj[static_cast<std::size_t>(a)].find(b);
    if (found == adj[static_cast<std::size_t>(a)].end() || std::abs(found->second) != it.first) continue;  // stale
    const double s = found->second >= 0 ? 1.0 : -1.0;
    // Keep the heavier cluster (ties: the lower id) as `a`, merge `b` into it.
    if (weight[static_cast<std::size_t>(b)] > weight[static_cast<std::size_t>(a)] ||
        (weight[static_cast<std::size_t>(b)] == weight[static_cast<std::size_t>(a)] && b < a))
      std::swap(a, b);
    const auto as = static_cast<std::size_t>(a), bs = static_cast<std::size_t>(b);
    for (int m : members[bs]) sign[static_cast<std::size_t>(m)] *= s;
    members[as].insert(members[as].end(), members[bs].begin(), members[bs].end());
    members[bs].clear();
    weight[as] += weight[bs];
    alive[bs] = 0;
    adj[as].erase(b);
    for (const auto& [c, v] : adj[bs]) {
      if (c == a) continue;
      auto& cs = adj[static_cast<std::size_t>(c)];
      cs.erase(b);
      const double w = (adj[as][c] += s * v);
      cs[a] = w;
      heap.push({std::abs(w), {-std::min(a, c), -std::max(a, c)}});
    }
    adj[bs].clear();
  }
  std::vector<int> cluster_of(np, -1);
  for (std::size_t k = 0; k < np; ++k)
    for (int m : members[k]) cluster_of[static_cast<std::size_t>(m)] = static_cast<int>(k);
  std::vector<int> index(np, -1);
  for (int root : patch_order) {
    const int c = cluster_of[static_cast<std::size_t>(root)];
    if (index[static_cast<std::size_t>(c)] >= 0) continue;
    index[static_cast<std::size_t>(c)] = static_cast<int>(components.size());
    components.push_back(members[static_cast<std::size_t>(c)]);
  }
  return sign;
}

}  // namespace

PatchOrientationResult orient_normals_patches(const Points& P, const Neighbourhoods& nb, Points& N,
                                              const PatchOrientationParams& params, double delta, const Points* input) {
  const std::size_t n = nb.size();
  if (static_cast<std::size_t>(N.rows()) != n || static_cast<std::size_t>(P.rows()) != n)
    throw InvalidInputError("orient_normals_patches: P, N and the neighbourhoods differ in size");
  if (input && input->rows() != P.rows())
    throw InvalidInputError("orient_normals_patches: the input positions differ in size from P");
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double cos_smooth = std::cos(kSmoothAngleDeg * kDeg);
  const double cos_patch = std::cos(kPatchAngleDeg * kDeg);
  const std::size_t min_size = kMinCreasePatchPoints;

  // Reference normals: sharp normals, anchored at the centroid of the ball they come from.
  PatchOrientationResult res;
  std::vector<double> residual;
  Points N0, C0;
  fit_balls(P, nb, N0, residual, &C0);
  const std::vector<int> best = best_balls(nb, residual);
  Points& S = res.reference;
  S.resize(P.rows(), 3);
  Points A(P.rows(), 3);
  for (std::size_t i = 0; i < n; ++i) {
    S.row(static_cast<Eigen::Index>(i)) = N0.row(best[i]);
    A.row(static_cast<Eigen::Index>(i)) = C0.row(best[i]);
  }

  // Symmetric adjacency: the rows of nb plus their transpose (the kNN fallback is asymmetric).
  const ReverseEntries rev = transpose_neighbourhoods(nb);
  const std::vector<int> row_of = entry_rows(nb);
  auto for_neighbours = [&](std::size_t u, auto&& fn) {
    for (std::size_t e = nb.offset[u]; e < nb.offset[u + 1]; ++e)
      if (nb.index[e] != static_cast<int>(u)) fn(nb.index[e]);
    for (std::size_t t = rev.offset[u]; t < rev.offset[u + 1]; ++t)
      if (row_of[rev.entry[t]] != static_cast<int>(u)) fn(row_of[rev.entry[t]]);
  };

  // 1. Smooth patches, seeds by increasing residual of their own ball.
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double ra = residual[static_cast<std::size_t>(best[static_cast<std::size_t>(a)])],
                 rb = residual[static_cast<std::size_t>(best[static_cast<std::size_t>(b)])];
    return ra < rb || (ra == rb && a < b);
  });
  std::vector<int>& patch = res.patch;
  patch.assign(n, -1);
  std::vector<std::size_t> patch_size;
  std::vector<int> queue;
  // Support of a candidate: the members of the current patch (stamp) linked to it so far, and
  // the sum of their n_u . n_v (its orientation once it joins).
  std::vector<int> stamp(n, -1), support(n, 0);
  std::vector<double> support_dot(n, 0.0);
  const auto min_support = static_cast<std::size_t>(kMinSupport);
  for (int seed : order) {
    if (patch[static_cast<std::size_t>(seed)] >= 0) continue;
    const int id = static_cast<int>(patch_size.size());
    const Eigen::RowVector3d m = S.row(seed);
    patch[static_cast<std::size_t>(seed)] = id;
    queue.assign(1, seed);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int u = queue[q];
      for_neighbours(static_cast<std::size_t>(u), [&](int v) {
        const auto vs = static_cast<std::size_t>(v);
        if (patch[vs] >= 0) return;
        const double d = S.row(u).dot(S.row(v));
        if (std::abs(d) < cos_smooth || std::abs(m.dot(S.row(v))) < cos_patch) return;
        if (stamp[vs] != id) {
          stamp[vs] = id;
          support[vs] = 0;
          support_dot[vs] = 0.0;
        }
        ++support[vs];
        support_dot[vs] += d;
        if (static_cast<std::size_t>(support[vs]) < std::min(min_support, queue.size())) return;
        if (support_dot[vs] < 0) S.row(v) *= -1.0;
        patch[vs] = id;
        queue.push_back(v);
      });
    }
    patch_size.push_back(queue.size());
  }
  const std::size_t np = patch_size.size();
  res.patches = static_cast<int>(np);

  // 2. Votes of the pairs across patches, summed per patch pair (in a fixed order).
  // Per pair: the normal vote n_i . n_j and the convexity vote (see the header); per patch pair
  // also the sums of the normals of either side, whose angle tells a crease from a smooth seam.
  struct Vote {
    int a, b;
    double dot, conv;
    Eigen::RowVector3d na, nb;  // normal of the side in patch a, in patch b
  };
  std::vector<Vote> votes;
  // Noise level: the median angle between the normal lines of each point's own ball and of its
  // best ball.
  std::vector<double> within(n);
  for (std::size_t i = 0; i < n; ++i)
    within[i] = std::abs(N0.row(static_cast<Eigen::Index>(i)).dot(S.row(static_cast<Eigen::Index>(i))));
  double crease_deg = kCreaseAngleDeg;
  if (!within.empty()) {
    auto mid = within.begin() + static_cast<std::ptrdiff_t>(within.size() / 2);
    std::nth_element(within.begin(), mid, within.end());
    const double median_deg = std::acos(std::min(1.0, *mid)) / kDeg;
    crease_deg = std::min(89.0, std::max(crease_deg, kCreaseNoiseFactor * median_deg));
    res.noise_angle_deg = median_deg;
  }
  const double cos_crease = std::cos(crease_deg * kDeg);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = nb.offset[i]; e < nb.offset[i + 1]; ++e) {
      const auto j = static_cast<std::size_t>(nb.index[e]);
      const int pa = patch[i], pb = patch[j];
      if (pa == pb) continue;
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      const Eigen::RowVector3d d = A.row(jj) - A.row(ii);
      const double len = d.norm();
      const double si = d.dot(S.row(ii)), sj = -d.dot(S.row(jj));
      const double conv = len > 0 ? (si * sj >= 0 ? 1.0 : -1.0) * std::min(std::abs(si), std::abs(sj)) / len : 0.0;
      if (pa < pb)
        votes.push_back({pa, pb, S.row(ii).dot(S.row(jj)), conv, S.row(ii), S.row(jj)});
      else
        votes.push_back({pb, pa, S.row(ii).dot(S.row(jj)), conv, S.row(jj), S.row(ii)});
    }
  std::stable_sort(votes.begin(), votes.end(),
                   [](const Vote& x, const Vote& y) { return x.a < y.a || (x.a == y.a && x.b < y.b); });
  // Summed vote of each adjacent patch pair: the convexity sum
  // where the mean normals of the two sides' boundary points are more than crease_angle_deg
  // apart (as lines), the normal sum otherwise.
  std::vector<PatchEdge> edges;
  for (std::size_t k = 0; k < votes.size();) {
    double dot = 0, conv = 0;
    Eigen::RowVector3d na = Eigen::RowVector3d::Zero(), nbs = Eigen::RowVector3d::Zero();
    std::size_t l = k;
    for (; l < votes.size() && votes[l].a == votes[k].a && votes[l].b == votes[k].b; ++l) {
      dot += votes[l].dot;
      conv += votes[l].conv;
      na += votes[l].na;
      nbs += votes[l].nb;
    }
    const double la = na.norm(), lb = nbs.norm();
    const bool crease = la > 0 && lb > 0 && std::abs(na.dot(nbs)) < cos_crease * la * lb &&
                        std::min(patch_size[static_cast<std::size_t>(votes[k].a)],
                                 patch_size[static_cast<std::size_t>(votes[k].b)]) >= min_size;
    edges.push_back({votes[k].a, votes[k].b, crease ? conv : dot});
    k = l;
  }

  // 3. Relative signs of the patches from the summed votes, per component of the patch graph
  // (greedy agglomeration); then the outward flip per component.
  std::vector<int> patch_order(np);
  for (std::size_t k = 0; k < np; ++k) patch_order[k] = static_cast<int>(k);
  std::stable_sort(patch_order.begin(), patch_order.end(), [&](int a, int b) {
    return patch_size[static_cast<std::size_t>(a)] > patch_size[static_cast<std::size_t>(b)];
  });
  Points sum_p = Points::Zero(static_cast<Eigen::Index>(np), 3), sum_n = Points::Zero(static_cast<Eigen::Index>(np), 3);
  std::vector<double> sum_np(np, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    sum_p.row(patch[i]) += P.row(ii);
    sum_n.row(patch[i]) += S.row(ii);
    sum_np[static_cast<std::size_t>(patch[i])] += S.row(ii).dot(P.row(ii));
  }
  std::vector<std::vector<int>> components;
  const std::vector<double> sign = agglomerative_signs(edges, patch_order, patch_size, components);
  std::vector<double> flip(np, 1.0);
  for (const std::vector<int>& members : components) {
    // Outward flip of the component (divergence theorem, as in orient_normals_mst):
    // sum_i s_patch(i) n_i . (p_i - c) from per-patch sums.
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    double count = 0;
    for (int u : members) {
      c += sum_p.row(u);
      count += static_cast<double>(patch_size[static_cast<std::size_t>(u)]);
    }
    c /= count;
    double flux = 0;
    for (int u : members) flux += sign[static_cast<std::size_t>(u)] * (sum_np[static_cast<std::size_t>(u)] - sum_n.row(u).dot(c));
    if (flux < 0)
      for (int u : members) flip[static_cast<std::size_t>(u)] = -1.0;
  }
  res.components = static_cast<int>(components.size());
  for (std::size_t k = 0; k < np; ++k) flip[k] *= sign[k];
  for (std::size_t i = 0; i < n; ++i) S.row(static_cast<Eigen::Index>(i)) *= flip[static_cast<std::size_t>(patch[i])];
  if (params.parity.enabled && n > 6) {
    const ThinSheetInput thin{input ? *input : P, &res.two_sheets};
    res.parity = check_patch_signs(P, delta > 0 ? delta : average_spacing(P), patch, np, params.parity, S, &thin);
  }
  log_debug("orient_normals_patches: ", np, " patches, ", edges.size(), " patch pairs, ", res.components,
            " components; parity: ", res.parity.decided_fraction, " of the rays decided, ",
            res.parity.flipped_patches, " patches and ", res.parity.flipped_points, " points flipped, ",
            res.parity.mixed_patches, " mixed patches, ", res.parity.thin_points, " thin-sheet points (",
            res.parity.thin_flipped, " flipped)");
  // 4. The given normals follow the reference.
  orient_normals_like(S, N);
  return res;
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
