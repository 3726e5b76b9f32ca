#include "pipeline/pca_normals.h"

#include "core/errors.h"
#include "core/log.h"
#include "core/spacing.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/ray_parity.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <utility>
#include <vector>

namespace rfeps::pipeline {

Points pca_normals(const Points& P, const Neighbourhoods& nb) {
  std::vector<double> residual;
  return pca_normals(P, nb, residual);
}

namespace {

// PCA fit of every r-ball: normals (rows of N), residuals and, when `C` is non-null, the ball
// centroids (rows of *C; the point itself for balls of fewer than 3 points); when `variance` is
// non-null, the smallest eigenvalue of each ball's covariance (see ball_plane_variance).
void fit_balls(const Points& P, const Neighbourhoods& nb, Points& N, std::vector<double>& residual, Points* C,
               std::vector<double>* variance = nullptr) {
  const Eigen::Index n = P.rows();
  N.resize(n, 3);
  if (C) *C = P;
  residual.assign(static_cast<std::size_t>(n), 1.0);
  if (variance) variance->assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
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
    if (C) C->row(i) = c.transpose();
    Eigen::Matrix3d Cv = Eigen::Matrix3d::Zero();
    for (const int* j = nb.begin(s); j != nb.end(s); ++j) {
      const Eigen::Vector3d d = P.row(*j).transpose() - c;
      Cv.noalias() += d * d.transpose();
    }
    // The variance by the iterative solver on the covariance itself: computeDirect's closed-form
    // roots leave ~1e-20 of the trace where the exact smallest eigenvalue is 0 (a noise-free plane).
    if (variance)
      (*variance)[s] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Cv / static_cast<double>(k),
                                                                      Eigen::EigenvaluesOnly)
                           .eigenvalues()(0);
    // Scale to O(1) so the direct (closed-form) eigen solver keeps its accuracy.
    const double tr = Cv.trace();
    if (!(tr > 0)) {
      N.row(i) << 0, 0, 1;
      continue;
    }
    Cv /= tr;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(Cv);
    Eigen::Vector3d v = es.eigenvectors().col(0);
    // computeDirect loses accuracy when the two smallest eigenvalues are close; polish with
    // one iterative solve in that rare case.
    if (es.eigenvalues()(1) - es.eigenvalues()(0) < 1e-6) {
      es.compute(Cv);
      v = es.eigenvectors().col(0);
    }
    N.row(i) = v.normalized().transpose();
    residual[s] = std::max(0.0, es.eigenvalues()(0));  // Cv has unit trace
  }
}

// Index of the best-fitting ball containing each point (see sharp_pca_normals).
std::vector<int> best_balls(const Neighbourhoods& nb, const std::vector<double>& residual) {
  const std::size_t n = nb.size();
  std::vector<int> best(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    int b = static_cast<int>(i);
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
      const double rj = residual[static_cast<std::size_t>(*j)], rb = residual[static_cast<std::size_t>(b)];
      if (rj < rb || (rj == rb && *j < b)) b = *j;
    }
    best[i] = b;
  }
  return best;
}

}  // namespace

Points pca_normals(const Points& P, const Neighbourhoods& nb, std::vector<double>& residual) {
  Points N;
  fit_balls(P, nb, N, residual, nullptr);
  return N;
}

std::vector<double> ball_plane_variance(const Points& P, const Neighbourhoods& nb) {
  Points N;
  std::vector<double> residual, variance;
  fit_balls(P, nb, N, residual, nullptr, &variance);
  return variance;
}

HeightQuadric fit_height_quadric(const Points& P, const int* first, const int* last, const Eigen::Vector3d& n,
                                 double f_min) {
  HeightQuadric f;
  const auto k = static_cast<std::size_t>(last - first);
  if (k < 8) return f;  // 6 unknowns: too few points for a meaningful comparison with the plane
  for (const int* j = first; j != last; ++j) f.c += P.row(*j).transpose();
  f.c /= static_cast<double>(k);
  for (const int* j = first; j != last; ++j) f.scale = std::max(f.scale, (P.row(*j).transpose() - f.c).norm());
  if (!(f.scale > 0)) return f;
  f.n = n;
  f.e1 = f.n.unitOrthogonal();
  f.e2 = f.n.cross(f.e1);
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  double hh = 0;  // heights over the plane through c
  for (const int* j = first; j != last; ++j) {
    const Eigen::Vector3d d = (P.row(*j).transpose() - f.c) / f.scale;
    const double u = d.dot(f.e1), v = d.dot(f.e2), h = d.dot(f.n);
    Eigen::Matrix<double, 6, 1> m;
    m << u * u, u * v, v * v, u, v, 1;
    A.noalias() += m * m.transpose();
    rhs += h * m;
    hh += h * h;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
  if (ldlt.info() != Eigen::Success) return f;
  f.x = ldlt.solve(rhs);
  if (!f.x.allFinite()) return f;
  // The best plane h = x3 u + x4 v + x5: the lower right 3x3 block.
  const Eigen::LDLT<Eigen::Matrix3d> lin(A.bottomRightCorner<3, 3>());
  if (lin.info() != Eigen::Success) return f;
  const Eigen::Vector3d xl = lin.solve(rhs.tail<3>());
  if (!xl.allFinite()) return f;
  const double plane_rss = std::max(0.0, hh - xl.dot(rhs.tail<3>()));
  const double quadric_rss = std::max(0.0, hh - f.x.dot(rhs));
  // Curved only when the quadric's 3 extra unknowns explain significantly more than noise would:
  // F ~ F(3, k - 6) on a noisy plane.
  f.curved = plane_rss > 1e-14 * static_cast<double>(k) &&
             (plane_rss - quadric_rss) * static_cast<double>(k - 6) > 3 * f_min * quadric_rss;
  return f;
}

bool HeightQuadric::normal_at(const Eigen::Vector3d& p, Eigen::Vector3d& out) const {
  constexpr double kMaxTiltTan2 = 1.0;  // tan^2(45 degrees)
  if (!curved) return false;
  const Eigen::Vector3d d = (p - c) / scale;
  const double u = d.dot(e1), v = d.dot(e2);
  const double hu = 2 * x(0) * u + x(1) * v + x(3), hv = x(1) * u + 2 * x(2) * v + x(4);
  if (hu * hu + hv * hv > kMaxTiltTan2) return false;
  out = (n - hu * e1 - hv * e2).normalized();
  return true;
}

namespace {

// sharp_pca_normals' curvature correction (see pca_normals.h): a quadric height field over the
// best ball's PCA frame, evaluated at p_i, where it fits much better than the plane. One fit per
// ball that is some point's best (many points share one), then one evaluation per point.
void curvature_correct(const Points& P, const Neighbourhoods& nb, const Points& N0, const std::vector<int>& best,
                       double f_min, Points& N) {
  const std::size_t np = static_cast<std::size_t>(P.rows());
  std::vector<int> slot(np, -1), balls;
  for (std::size_t i = 0; i < np; ++i) {
    const auto b = static_cast<std::size_t>(best[i]);
    if (slot[b] < 0) {
      slot[b] = static_cast<int>(balls.size());
      balls.push_back(static_cast<int>(b));
    }
  }
  std::vector<HeightQuadric> fits(balls.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t t = 0; t < static_cast<std::ptrdiff_t>(balls.size()); ++t) {
    const auto sb = static_cast<std::size_t>(balls[static_cast<std::size_t>(t)]);
    fits[static_cast<std::size_t>(t)] =
        fit_height_quadric(P, nb.begin(sb), nb.end(sb), N0.row(static_cast<Eigen::Index>(sb)).transpose(), f_min);
  }
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const HeightQuadric& f =
        fits[static_cast<std::size_t>(slot[static_cast<std::size_t>(best[static_cast<std::size_t>(i)])])];
    Eigen::Vector3d m;
    if (f.normal_at(P.row(i).transpose(), m)) N.row(i) = m.transpose();
  }
}

}  // namespace

Points sharp_pca_normals(const Points& P, const Neighbourhoods& nb, double curvature_f) {
  if (!(curvature_f >= 0) || !std::isfinite(curvature_f))
    throw InvalidInputError("sharp_pca_normals: curvature_f must be finite and >= 0");
  std::vector<double> residual;
  Points N0;
  fit_balls(P, nb, N0, residual, nullptr);
  const std::vector<int> best = best_balls(nb, residual);
  Points N(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) N.row(i) = N0.row(best[static_cast<std::size_t>(i)]);
  if (curvature_f > 0) curvature_correct(P, nb, N0, best, curvature_f, N);
  return N;
}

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

void PatchOrientationParams::validate() const {
  parity.validate();
  if (!(smooth_angle_deg > 0 && smooth_angle_deg <= patch_angle_deg && patch_angle_deg < 90))
    throw InvalidInputError("orientation: need 0 < smooth_angle_deg <= patch_angle_deg < 90, got " +
                            std::to_string(smooth_angle_deg) + " and " + std::to_string(patch_angle_deg));
  if (!(crease_angle_deg >= 0 && crease_angle_deg < 90))
    throw InvalidInputError("orientation: crease_angle_deg must be in [0, 90), got " + std::to_string(crease_angle_deg));
  if (!(crease_noise_factor >= 0) || !std::isfinite(crease_noise_factor))
    throw InvalidInputError("orientation: crease_noise_factor must be finite and >= 0, got " +
                            std::to_string(crease_noise_factor));
  if (min_support < 1)
    throw InvalidInputError("orientation: min_support must be >= 1, got " + std::to_string(min_support));
  if (min_crease_patch_points < 1)
    throw InvalidInputError("orientation: min_crease_patch_points must be >= 1, got " +
                            std::to_string(min_crease_patch_points));
}

namespace {

// A pair of adjacent patches a < b with its summed vote v (> 0: same orientation).
struct PatchEdge {
  int a, b;
  double v;
};

// PatchPropagation::SpanningTree: signs along a maximum spanning tree of |v| per component of the
// patch graph (`edges`), grown from its largest patch (`patch_order`: by decreasing size). Fills
// `components` with the patches of each component.
std::vector<double> spanning_tree_signs(const std::vector<PatchEdge>& edges, const std::vector<int>& patch_order,
                                        const std::vector<std::size_t>& patch_size,
                                        std::vector<std::vector<int>>& components) {
  // Patch adjacency with the summed vote of each pair (CSR, both directions).
  const std::size_t nparts = patch_size.size();
  std::vector<std::size_t> poff(nparts + 1, 0);
  for (const PatchEdge& e : edges) {
    ++poff[static_cast<std::size_t>(e.a) + 1];
    ++poff[static_cast<std::size_t>(e.b) + 1];
  }
  for (std::size_t k = 0; k < nparts; ++k) poff[k + 1] += poff[k];
  std::vector<std::pair<int, double>> padj(poff[nparts]);
  {
    std::vector<std::size_t> fill(poff.begin(), poff.end() - 1);
    for (const PatchEdge& e : edges) {
      padj[fill[static_cast<std::size_t>(e.a)]++] = {e.b, e.v};
      padj[fill[static_cast<std::size_t>(e.b)]++] = {e.a, e.v};
    }
  }
  const std::size_t np = patch_size.size();
  std::vector<double> sign(np, 0.0);
  std::vector<int> component(np, -1);
  using Item = std::pair<double, std::pair<int, int>>;  // (|vote|, (-patch, signed parent + 1))
  std::priority_queue<Item> heap;
  for (int root : patch_order) {
    if (component[static_cast<std::size_t>(root)] >= 0) continue;
    const int comp = static_cast<int>(components.size());
    components.emplace_back();
    std::vector<int>& members = components.back();
    heap.push({0.0, {-root, 0}});
    while (!heap.empty()) {
      const Item it = heap.top();
      heap.pop();
      const int u = -it.second.first;
      const auto us = static_cast<std::size_t>(u);
      if (component[us] >= 0) continue;
      component[us] = comp;
      members.push_back(u);
      const int par = it.second.second;  // 0: root; else +-(parent + 1), sign = the vote's
      sign[us] = par == 0 ? 1.0 : sign[static_cast<std::size_t>(std::abs(par) - 1)] * (par > 0 ? 1.0 : -1.0);
      for (std::size_t k = poff[us]; k < poff[us + 1]; ++k) {
        const int v = padj[k].first;
        if (component[static_cast<std::size_t>(v)] >= 0) continue;
        heap.push({std::abs(padj[k].second), {-v, padj[k].second >= 0 ? u + 1 : -(u + 1)}});
      }
    }
  }
  return sign;
}

// PatchPropagation::Agglomerative: greedy signed agglomeration. Every patch starts as a cluster;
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
  params.validate();
  const std::size_t n = nb.size();
  if (static_cast<std::size_t>(N.rows()) != n || static_cast<std::size_t>(P.rows()) != n)
    throw InvalidInputError("orient_normals_patches: P, N and the neighbourhoods differ in size");
  if (input && input->rows() != P.rows())
    throw InvalidInputError("orient_normals_patches: the input positions differ in size from P");
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double cos_smooth = std::cos(params.smooth_angle_deg * kDeg);
  const double cos_patch = std::cos(params.patch_angle_deg * kDeg);
  const auto min_size = static_cast<std::size_t>(params.min_crease_patch_points);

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
  const auto min_support = static_cast<std::size_t>(params.min_support);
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
  double crease_deg = params.crease_angle_deg;
  if (!within.empty()) {
    auto mid = within.begin() + static_cast<std::ptrdiff_t>(within.size() / 2);
    std::nth_element(within.begin(), mid, within.end());
    const double median_deg = std::acos(std::min(1.0, *mid)) / kDeg;
    crease_deg = std::min(89.0, std::max(crease_deg, params.crease_noise_factor * median_deg));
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
  // (spanning tree or agglomeration, see PatchPropagation); then the outward flip per component.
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
  const std::vector<double> sign =
      params.propagation == PatchPropagation::SpanningTree
          ? spanning_tree_signs(edges, patch_order, patch_size, components)
          : agglomerative_signs(edges, patch_order, patch_size, components);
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
