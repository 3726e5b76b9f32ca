#include "pipeline/ray_parity.h"

#include "core/errors.h"
#include "core/log.h"
#include "core/mesh_topology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace rfeps::pipeline {

namespace {
constexpr std::int64_t kMaxCells = std::int64_t(1) << 23;

// Step 3b's constants (RayParityParams, PatchOrientationParams::parity), set in
// rfeps-consolidation-9 on the 14 models of results/paper_defaults_builtin_cgal4 (figures in
// orient_normals.h at step 3b of orient_normals_patches and in README history):
// disc radius and the gap that joins hits into one crossing, in units of delta: a sheet is many
// overlapping noisy discs (1 delta gave wedge150 at 0.5% 0.061 clear flips against 0.057 at 1.5).
constexpr double kDiscRadius = 1.5;
constexpr double kGap = 1.0;
// Rays per patch (from points spread over its members), and the votes: a patch flips when this
// share of its decided points, and at least this many, say inward; it joins two sheets when its
// minority is at least this share; the check is skipped when fewer of all cast points decide (an
// open surface, whose rays escape through its holes).
constexpr int kRaysPerPatch = 64;
constexpr double kMajority = 0.75;
constexpr int kMinDecided = 8;
constexpr double kMixedFraction = 0.2;
constexpr double kMinDecidedFraction = 0.5;

// Step 3c's constants (RayParityParams::thin_sheets).
// The neighbours of the same sheet pair: normal lines within the angle of step 1's filter.
constexpr double kThinLineAngleDeg = 30.0;
// The moments are taken over balls of this radius (units of delta; the r-ball at noise, whatever
// the adaptive radius chose): walls up to ~r thick show as two sheets, and the 2-delta balls of
// clean and lightly noisy input hold too few points (measured on the L-bracket at 0.25% noise: 5%
// of the points of its single sheets under the threshold with 2-delta balls, 0.6% with 3-delta).
constexpr double kThinRadius = 3.0;
// A ball's moments are noisy (~60 points): averaged over the balls twice.
constexpr int kThinSmoothingPasses = 2;
// Two sheets when the smoothed kurtosis of the offsets is below this. One noisy sheet: 3 (a
// Gaussian); measured on the cube, L-bracket, cylinder and wedge30 at 0.5% noise (50K), the 5th
// percentile of the smoothed statistic is 2.5, and under 0.2% of the points fall below 2.2. Two
// equal sheets t apart with noise sigma: (3 + 6a + a^2) / (1 + a)^2, a = (t / 2 sigma)^2, which is
// 2.2 at t = 2.6 sigma, where the side of a point is right with probability Phi(1.3) = 0.90;
// measured on abc9 (a 2.1-delta cup wall, 0.5% noise): 97% of its points below, their side right
// for 98% of them; on abc3, 49% (its thin lower walls), 98% right.
constexpr double kThinKurtosis = 2.2;
// ... and when their spread exceeds this (units of delta): a clean sheet has none.
constexpr double kThinSpreadFloor = 0.1;
// ... and when the centroids of the input points above and below the mid-surface lie closer than
// this fraction of the ball's radius along the surface: two sheets one above the other (a wall, a
// slot) have them together (up to the noise of a ~60-point mean, ~0.1), a step between two
// levels ~0.85 apart (the centroids of two half discs).
constexpr double kThinStepSeparation = 0.4;

// Step 3c (RayParityParams::thin_sheets): two sheets where the offsets of step 1 are bimodal, and
// whether the space beyond them is outside (a wall) or inside (a slot).
void thin_sheet_signs(const DiscScene& scene, const Points& P, double delta, const ThinSheetInput& thin, Points& S,
                      ParityCheckResult& res) {
  const Points& Q = thin.input;
  const auto n = static_cast<std::size_t>(P.rows());
  if (thin.signed_points) thin.signed_points->assign(n, 0);
  if (n == 0) return;
  const double cos_line = std::cos(kThinLineAngleDeg * 3.14159265358979323846 / 180.0);
  // Per point: the offset e_i = (q_i - c_i) . n_i of its input position from the local
  // mid-surface c_i (the mean of the denoised points within kThinRadius whose normal lines are
  // within kThinLineAngleDeg of n_i), and the ball's moments of e^2 and e^4 over those points.
  // Only |n_j . n_i| is read, so no sign set here feeds back.
  std::vector<double> side(n, 0.0), m2(n, 0.0), m4(n, 0.0);
  std::vector<std::vector<int>> line(n);
  const KdTree tree(P);
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d ni = S.row(static_cast<Eigen::Index>(i)).transpose();
      tree.radius(P.row(static_cast<Eigen::Index>(i)).transpose(), kThinRadius * delta, idx, d2, true);
      std::vector<int>& mid = line[i];
      for (int j : idx)
        if (std::abs(S.row(j).dot(ni)) >= cos_line) mid.push_back(j);  // itself included
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j : mid) c += P.row(j).transpose();
    c /= static_cast<double>(std::max<std::size_t>(1, mid.size()));
    side[i] = (Q.row(static_cast<Eigen::Index>(i)).transpose() - c).dot(ni);
    }
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double a2 = 0, a4 = 0;
    for (int j : line[i]) {
      const double e2 = side[static_cast<std::size_t>(j)] * side[static_cast<std::size_t>(j)];
      a2 += e2;
      a4 += e2 * e2;
    }
    const double k = static_cast<double>(std::max<std::size_t>(1, line[i].size()));
    m2[i] = a2 / k;
    m4[i] = a4 / k;
  }
  for (int pass = 0; pass < kThinSmoothingPasses; ++pass) {
    std::vector<double> n2(n), n4(n);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      double a2 = 0, a4 = 0;
      for (int j : line[i]) {
        a2 += m2[static_cast<std::size_t>(j)];
        a4 += m4[static_cast<std::size_t>(j)];
      }
      const double k = static_cast<double>(std::max<std::size_t>(1, line[i].size()));
      n2[i] = a2 / k;
      n4[i] = a4 / k;
    }
    m2.swap(n2);
    m4.swap(n4);
  }
  // Two sheets: kurtosis m4 / m2^2 under kThinKurtosis (a single noisy sheet: 3) and a spread
  // above the floor (a clean sheet: 0) ...
  const double floor2 = (kThinSpreadFloor * delta) * (kThinSpreadFloor * delta);
  std::vector<std::uint8_t> two(n, 0);
  for (std::size_t i = 0; i < n; ++i) two[i] = m2[i] > floor2 && m4[i] < kThinKurtosis * m2[i] * m2[i];
  // ... one above the other, not side by side: at a step between two levels facing the same way
  // the points above and below the mid-surface lie in two halves of the ball (their centroids
  // ~0.85 of its radius apart along the surface), across a wall or a slot both halves cover it.
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    if (!two[i]) continue;
    const Eigen::Vector3d ni = S.row(static_cast<Eigen::Index>(i)).transpose();
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::Zero(), down = Eigen::Vector3d::Zero();
    for (int j : line[i]) c += P.row(j).transpose();
    c /= static_cast<double>(line[i].size());
    int nu = 0, nd = 0;
    for (int j : line[i]) {
      const Eigen::Vector3d q = Q.row(j).transpose();
      if ((q - c).dot(ni) > 0) {
        up += q;
        ++nu;
      } else {
        down += q;
        ++nd;
      }
    }
    if (nu == 0 || nd == 0) {
      two[i] = 0;
      continue;
    }
    Eigen::Vector3d apart = up / nu - down / nd;
    apart -= apart.dot(ni) * ni;
    if (apart.norm() > kThinStepSeparation * kThinRadius * delta) two[i] = 0;
  }
  std::vector<int> cand;
  for (std::size_t i = 0; i < n; ++i)
    if (two[i]) cand.push_back(static_cast<int>(i));
  if (cand.empty()) return;
  // Wall or slot: the parity of the rays that start just beyond the two sheets and leave along +n
  // and -n. Beyond a wall there is air on both sides (even, even); beyond a slot, material on both
  // (odd, odd). A ray that crosses another band of two sheets pulled together (another point of
  // `two`) crosses the surface twice there (the cavity of a thin-walled cup, seen from inside).
  const double gap = kGap * delta;
  std::vector<int> kind(cand.size(), 0);  // +1 wall, -1 slot, 0 neither
  std::vector<char> seen(cand.size(), 0);  // the point's own rays decide: its sheets lie apart
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t t = 0; t < cand.size(); ++t) {
    const auto i = static_cast<Eigen::Index>(cand[t]);
    const Eigen::Vector3d p = P.row(i).transpose(), d = S.row(i).transpose();
    const double w = 2.0 * std::sqrt(m2[static_cast<std::size_t>(i)]) + gap;
    const int up = scene.crossings(p + w * d, d, gap, &two) & 1, down = scene.crossings(p - w * d, -d, gap, &two) & 1;
    kind[t] = up == 0 && down == 0 ? 1 : (up == 1 && down == 1 ? -1 : 0);
    // Where step 1 left the two sheets apart (a clean wall or slot), the rays from the point itself
    // see the other sheet and decide, and 3b's sign stands; where it pulled them together they
    // leave the band on both sides alike.
    seen[t] = (scene.crossings(p, d, gap, &two) & 1) != (scene.crossings(p, -d, gap, &two) & 1);
  }
  // One decision per connected region of two-sheet points, when most of its points agree.
  std::vector<int> slot(n, -1);
  for (std::size_t t = 0; t < cand.size(); ++t) slot[static_cast<std::size_t>(cand[t])] = static_cast<int>(t);
  UnionFind uf(cand.size());
  for (std::size_t t = 0; t < cand.size(); ++t)
    for (int j : line[static_cast<std::size_t>(cand[t])])
      if (slot[static_cast<std::size_t>(j)] >= 0) uf.unite(t, static_cast<std::size_t>(slot[static_cast<std::size_t>(j)]));
  std::vector<int> vote(cand.size(), 0), members(cand.size(), 0);
  for (std::size_t t = 0; t < cand.size(); ++t) {
    vote[uf.find(t)] += kind[t];
    ++members[uf.find(t)];
  }
  // A wall or a slot extends over more than a ball: its region holds at least the points of a
  // disc of twice the ball's radius along the surface, four balls' worth (`ball`: the mean number
  // of points in one). Smaller regions are points whose offsets look bimodal near an edge (on the
  // block at 20K and 0.5%: one of 43 points along a convex edge, where rays that graze the
  // adjacent face decide nothing reliable).
  double ball = 0;
  for (const auto& l : line) ball += static_cast<double>(l.size());
  ball /= static_cast<double>(n);
  for (std::size_t t = 0; t < cand.size(); ++t) {
    const std::size_t root = uf.find(t);
    if (static_cast<double>(members[root]) < 4.0 * ball) continue;
    if (2 * std::abs(vote[root]) <= members[root]) continue;  // no majority: the signs of 3b stay
    const int v = vote[root];
    const auto i = static_cast<std::size_t>(cand[t]);
    if (seen[t]) continue;
    ++res.thin_points;
    if (thin.signed_points) (*thin.signed_points)[i] = 1;
    // A wall's sheets face away from their mid-surface, a slot's towards it.
    const double want = v > 0 ? side[i] : -side[i];
    if (want < 0) {
      S.row(static_cast<Eigen::Index>(i)) *= -1.0;
      ++res.thin_flipped;
      ++res.flipped_points;
    }
  }
}

}  // namespace

DiscScene::DiscScene(const Points& P, const Points& N, double radius) : P_(P), N_(N), radius_(radius) {
  if (P.rows() != N.rows())
    throw InvalidInputError("DiscScene: " + std::to_string(P.rows()) + " points but " + std::to_string(N.rows()) +
                            " normals");
  if (!(radius > 0) || !std::isfinite(radius))
    throw InvalidInputError("DiscScene: the disc radius must be finite and > 0, got " + std::to_string(radius));
  const Eigen::Index n = P.rows();
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  if (n > 0) {
    lo = P.colwise().minCoeff().transpose();
    hi = P.colwise().maxCoeff().transpose();
  }
  lo.array() -= radius;
  hi.array() += radius;
  lo_ = lo;
  h_ = 2.0 * radius;
  const Eigen::Vector3d ext = hi - lo;
  for (;;) {
    std::int64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      dims_[a] = std::max(1, static_cast<int>(std::ceil(ext(a) / h_)));
      total *= dims_[a];
    }
    if (total <= kMaxCells) break;
    h_ *= std::cbrt(static_cast<double>(total) / static_cast<double>(kMaxCells)) * 1.01;
  }
  const std::size_t cells = static_cast<std::size_t>(this->cells());
  auto cell_range = [&](Eigen::Index i, int* c0, int* c1) {
    for (int a = 0; a < 3; ++a) {
      c0[a] = std::clamp(static_cast<int>(std::floor((P(i, a) - radius - lo_(a)) / h_)), 0, dims_[a] - 1);
      c1[a] = std::clamp(static_cast<int>(std::floor((P(i, a) + radius - lo_(a)) / h_)), 0, dims_[a] - 1);
    }
  };
  auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(x);
  };
  offset_.assign(cells + 1, 0);
  int c0[3], c1[3];
  for (Eigen::Index i = 0; i < n; ++i) {
    cell_range(i, c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) ++offset_[index(x, y, z) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) offset_[c + 1] += offset_[c];
  entry_.resize(offset_[cells]);
  std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    cell_range(i, c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) entry_[fill[index(x, y, z)]++] = static_cast<std::uint32_t>(i);
  }
}

int DiscScene::crossings(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double gap,
                         const std::vector<std::uint8_t>* doubled) const {
  int c[3], step[3];
  double tmax[3], tdelta[3];
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double u = (o(a) - lo_(a)) / h_;
    c[a] = std::clamp(static_cast<int>(std::floor(u)), 0, dims_[a] - 1);
    if (d(a) > 0) {
      step[a] = 1;
      tmax[a] = ((c[a] + 1) * h_ + lo_(a) - o(a)) / d(a);
      tdelta[a] = h_ / d(a);
    } else if (d(a) < 0) {
      step[a] = -1;
      tmax[a] = (c[a] * h_ + lo_(a) - o(a)) / d(a);
      tdelta[a] = -h_ / d(a);
    } else {
      step[a] = 0;
      tmax[a] = kInf;
      tdelta[a] = kInf;
    }
  }
  const double r2 = radius_ * radius_;
  std::vector<double> hits, twice;  // twice: the hits of doubled discs
  double t0 = 0;
  for (;;) {
    const double t1 = std::min({tmax[0], tmax[1], tmax[2]});
    const std::size_t cell =
        (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(c[1])) *
            static_cast<std::size_t>(dims_[0]) +
        static_cast<std::size_t>(c[0]);
    for (std::uint32_t e = offset_[cell]; e < offset_[cell + 1]; ++e) {
      const auto j = static_cast<Eigen::Index>(entry_[e]);
      const Eigen::Vector3d m = N_.row(j).transpose();
      const double den = d.dot(m);
      if (std::abs(den) < 1e-9) continue;
      const Eigen::Vector3d q = P_.row(j).transpose();
      const double t = (q - o).dot(m) / den;
      // A hit belongs to the cell its point lies in, so that a disc stored in several cells
      // counts once (round-off at cell faces may count it twice; the gap merges such twins).
      if (!(t > 0) || t < t0 - 1e-12 || t > t1 + 1e-12) continue;
      if ((o + t * d - q).squaredNorm() <= r2) {
        hits.push_back(t);
        if (doubled && (*doubled)[static_cast<std::size_t>(j)]) twice.push_back(t);
      }
    }
    const int a = tmax[0] <= tmax[1] && tmax[0] <= tmax[2] ? 0 : (tmax[1] <= tmax[2] ? 1 : 2);
    if (step[a] == 0) break;
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= dims_[a]) break;
    t0 = t1;
    tmax[a] += tdelta[a];
  }
  if (twice.empty()) return count_crossings(hits, gap);
  // Crossings as in count_crossings; one that holds a doubled hit counts twice.
  std::sort(hits.begin(), hits.end());
  std::sort(twice.begin(), twice.end());
  int count = 0;
  double last = 0;
  bool open = false, dbl = false;
  std::size_t k = 0;
  for (double t : hits) {
    if (t - last > gap) {
      if (open) count += dbl ? 2 : 1;
      open = true;
      dbl = false;
    }
    while (k < twice.size() && twice[k] <= t) {
      dbl = dbl || (open && twice[k] == t);
      ++k;
    }
    last = t;
  }
  if (open) count += dbl ? 2 : 1;
  return count;
}

int count_crossings(std::vector<double>& hits, double gap) {
  std::sort(hits.begin(), hits.end());
  int count = 0;
  double last = 0;
  for (double t : hits) {
    if (t - last > gap) ++count;
    last = t;
  }
  return count;
}

int parity_vote(const DiscScene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double gap) {
  const int plus = scene.crossings(p, n, gap) & 1, minus = scene.crossings(p, -n, gap) & 1;
  if (plus == 0 && minus == 1) return 1;
  if (plus == 1 && minus == 0) return -1;
  return 0;
}

ParityCheckResult check_patch_signs(const Points& P, double delta, const std::vector<int>& patch, std::size_t np,
                                    const RayParityParams& pp, Points& S, const ThinSheetInput* thin) {
  if (thin && thin->input.rows() != P.rows())
    throw InvalidInputError("check_patch_signs: the thin-sheet input positions differ in size from P");
  ParityCheckResult res;
  res.ran = true;
  std::vector<std::vector<int>> members(np);
  for (std::size_t i = 0; i < patch.size(); ++i) members[static_cast<std::size_t>(patch[i])].push_back(static_cast<int>(i));
  std::vector<int> sample;
  std::vector<int> sample_patch;
  const auto k_max = static_cast<std::size_t>(kRaysPerPatch);
  for (std::size_t k = 0; k < np; ++k) {
    const std::size_t m = members[k].size(), take = std::min(m, k_max);
    for (std::size_t t = 0; t < take; ++t) {
      sample.push_back(members[k][(2 * t + 1) * m / (2 * take)]);
      sample_patch.push_back(static_cast<int>(k));
    }
  }
  const DiscScene scene(P, S, kDiscRadius * delta);
  const double gap = kGap * delta;
  std::vector<int> vote(sample.size(), 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t t = 0; t < sample.size(); ++t) {
    const auto i = static_cast<Eigen::Index>(sample[t]);
    vote[t] = parity_vote(scene, P.row(i).transpose(), S.row(i).transpose(), gap);
  }
  std::vector<int> decided(np, 0), inward(np, 0);
  std::size_t total = 0;
  for (std::size_t t = 0; t < sample.size(); ++t) {
    if (vote[t] == 0) continue;
    ++total;
    ++decided[static_cast<std::size_t>(sample_patch[t])];
    inward[static_cast<std::size_t>(sample_patch[t])] += vote[t] < 0;
  }
  res.decided_fraction = sample.empty() ? 0.0 : static_cast<double>(total) / static_cast<double>(sample.size());
  if (res.decided_fraction < kMinDecidedFraction) {
    log_debug("orient_normals_patches: parity check skipped, ", res.decided_fraction,
              " of the rays decided (open surface, or thin walls that step 1 pulled together)");
    if (thin && pp.thin_sheets) thin_sheet_signs(scene, P, delta, *thin, S, res);
    return res;
  }
  // Patches whose decided points mostly say inward flip; where the minority is at least
  // mixed_fraction of them, the patch joins two sheets (a thin wedge or plate), and every one of
  // its points takes the sign its own rays give (undecided points keep the patch's).
  std::vector<char> flip(np, 0);
  std::vector<int> mixed_points;
  for (std::size_t k = 0; k < np; ++k) {
    if (decided[k] < kMinDecided) continue;
    const int in = inward[k], out = decided[k] - inward[k];
    if (static_cast<double>(in) >= kMajority * decided[k]) {
      flip[k] = 1;
      ++res.flipped_patches;
      res.flipped_points += static_cast<int>(members[k].size());
    }
    if (static_cast<double>(std::min(in, out)) >= kMixedFraction * decided[k]) {
      ++res.mixed_patches;
      mixed_points.insert(mixed_points.end(), members[k].begin(), members[k].end());
    }
  }
  for (std::size_t i = 0; i < patch.size(); ++i)
    if (flip[static_cast<std::size_t>(patch[i])]) S.row(static_cast<Eigen::Index>(i)) *= -1.0;
  std::vector<int> own(mixed_points.size(), 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t t = 0; t < mixed_points.size(); ++t) {
    const auto i = static_cast<Eigen::Index>(mixed_points[t]);
    own[t] = parity_vote(scene, P.row(i).transpose(), S.row(i).transpose(), gap);
  }
  for (std::size_t t = 0; t < mixed_points.size(); ++t)
    if (own[t] < 0) {
      S.row(static_cast<Eigen::Index>(mixed_points[t])) *= -1.0;
      ++res.flipped_points;
    }
  if (thin && pp.thin_sheets) thin_sheet_signs(scene, P, delta, *thin, S, res);
  return res;
}

}  // namespace rfeps::pipeline
