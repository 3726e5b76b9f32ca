#include "pipeline/ray_parity.h"

#include "core/errors.h"
#include "core/log.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace rfeps::pipeline {

namespace {
constexpr std::int64_t kMaxCells = std::int64_t(1) << 23;

// Step 3c (RayParityParams::thin_sheets).
void thin_sheet_signs(const DiscScene& scene, const Points& P, double delta, const RayParityParams& pp,
                             const ThinSheetInput& thin, Points& S, ParityCheckResult& res) {
  const Neighbourhoods& nb = thin.nb;
  const Points& Q = thin.input;
  const auto n = static_cast<std::size_t>(P.rows());
  if (n == 0) return;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double cos_thin = std::cos(pp.thin_angle_deg * kDeg);
  // Per point: its side of the local mid-surface, m = (q_i - c_i) . n_i, and the spread v of the
  // input positions about that surface (their normal lines within thin_angle_deg of n_i). Only
  // |n_j . n_i| is read, so no sign set here feeds back.
  std::vector<double> side(n, 0.0), spread(n, 0.0);
#pragma omp parallel
  {
    std::vector<int> mid;  // the neighbours that make up the point's mid-surface
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d ni = S.row(static_cast<Eigen::Index>(i)).transpose();
      mid.clear();
      for (const int* j = nb.begin(i); j != nb.end(i); ++j)
        if (static_cast<std::size_t>(*j) != i && std::abs(S.row(*j).dot(ni)) >= cos_thin) mid.push_back(*j);
      if (mid.empty()) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int j : mid) c += P.row(j).transpose();
      c /= static_cast<double>(mid.size());
      side[i] = (Q.row(static_cast<Eigen::Index>(i)).transpose() - c).dot(ni);
      double v = side[i] * side[i];
      for (int j : mid) {
        const double r = (Q.row(j).transpose() - c).dot(ni);
        v += r * r;
      }
      spread[i] = v / static_cast<double>(mid.size() + 1);
    }
  }
  for (int pass = 0; pass < pp.thin_smoothing_passes; ++pass) {
    std::vector<double> next(n, 0.0);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      double sum = 0;
      for (const int* j = nb.begin(i); j != nb.end(i); ++j) sum += spread[static_cast<std::size_t>(*j)];
      next[i] = nb.count(i) ? sum / static_cast<double>(nb.count(i)) : spread[i];
    }
    spread.swap(next);
  }
  std::vector<double> sorted(spread);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
  const double threshold =
      pp.thin_spread_ratio * sorted[n / 2] + (pp.thin_min_excess * delta) * (pp.thin_min_excess * delta);
  std::vector<int> candidates;
  for (std::size_t i = 0; i < n; ++i)
    if (spread[i] > threshold) candidates.push_back(static_cast<int>(i));
  const double gap = pp.gap * delta;
  std::vector<char> thin_point(candidates.size(), 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t t = 0; t < candidates.size(); ++t) {
    const auto i = static_cast<Eigen::Index>(candidates[t]);
    const Eigen::Vector3d p = P.row(i).transpose(), d = S.row(i).transpose();
    thin_point[t] = scene.crossings(p, d, gap) == 0 && scene.crossings(p, -d, gap) == 0;
  }
  // Two sheets nearby: within thin_radius delta, the denoised points whose normal lines are
  // within thin_angle_deg of n_i spread along n_i over more than thin_separation delta (the
  // sheets of the crease where step 1 left them apart); one sheet (an open face) does not.
  // (No tree when no candidate's rays escaped.)
  if (std::find(thin_point.begin(), thin_point.end(), 1) != thin_point.end()) {
    const KdTree tree(P);
#pragma omp parallel
    {
      std::vector<int> idx;
      std::vector<double> d2, off;
#pragma omp for schedule(dynamic, 32)
      for (std::size_t t = 0; t < candidates.size(); ++t) {
        if (!thin_point[t]) continue;
        const auto i = static_cast<Eigen::Index>(candidates[t]);
        const Eigen::Vector3d p = P.row(i).transpose(), ni = S.row(i).transpose();
        tree.radius(p, pp.thin_radius * delta, idx, d2, false);
        off.clear();
        for (int j : idx)
          if (std::abs(S.row(j).dot(ni)) >= cos_thin) off.push_back((P.row(j).transpose() - p).dot(ni));
        if (off.size() < 10) {
          thin_point[t] = 0;
          continue;
        }
        // The 10th and 90th percentiles (order statistics; no full sort needed).
        const auto k_lo = static_cast<std::ptrdiff_t>(off.size() / 10);
        const auto k_hi = static_cast<std::ptrdiff_t>(off.size() - 1 - off.size() / 10);
        std::nth_element(off.begin(), off.begin() + k_lo, off.end());
        const double lo = off[static_cast<std::size_t>(k_lo)];
        std::nth_element(off.begin() + k_lo + 1, off.begin() + k_hi, off.end());
        const double hi = off[static_cast<std::size_t>(k_hi)];
        thin_point[t] = hi - lo >= pp.thin_separation * delta;
      }
    }
  }
  for (std::size_t t = 0; t < candidates.size(); ++t) {
    if (!thin_point[t]) continue;
    const auto i = static_cast<std::size_t>(candidates[t]);
    ++res.thin_points;
    if (side[i] < 0) {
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

int DiscScene::crossings(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double gap) const {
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
  std::vector<double> hits;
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
      if ((o + t * d - q).squaredNorm() <= r2) hits.push_back(t);
    }
    const int a = tmax[0] <= tmax[1] && tmax[0] <= tmax[2] ? 0 : (tmax[1] <= tmax[2] ? 1 : 2);
    if (step[a] == 0) break;
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= dims_[a]) break;
    t0 = t1;
    tmax[a] += tdelta[a];
  }
  return count_crossings(hits, gap);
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

void RayParityParams::validate() const {
  if (!(disc_radius > 0) || !std::isfinite(disc_radius) || !(gap > 0) || !std::isfinite(gap))
    throw InvalidInputError("orientation parity: disc_radius and gap must be finite and > 0, got " +
                            std::to_string(disc_radius) + " and " + std::to_string(gap));
  if (rays_per_patch < 1 || min_decided < 1)
    throw InvalidInputError("orientation parity: rays_per_patch and min_decided must be >= 1, got " +
                            std::to_string(rays_per_patch) + " and " + std::to_string(min_decided));
  if (!(majority > 0.5 && majority <= 1))
    throw InvalidInputError("orientation parity: majority must be in (0.5, 1], got " + std::to_string(majority));
  if (!(mixed_fraction > 0 && mixed_fraction <= 0.5))
    throw InvalidInputError("orientation parity: mixed_fraction must be in (0, 0.5], got " +
                            std::to_string(mixed_fraction));
  if (!(min_decided_fraction >= 0 && min_decided_fraction <= 1))
    throw InvalidInputError("orientation parity: min_decided_fraction must be in [0, 1], got " +
                            std::to_string(min_decided_fraction));
  if (!(thin_angle_deg > 0 && thin_angle_deg < 90))
    throw InvalidInputError("orientation parity: thin_angle_deg must be in (0, 90), got " +
                            std::to_string(thin_angle_deg));
  if (!(thin_spread_ratio >= 1) || !std::isfinite(thin_spread_ratio) || !(thin_min_excess >= 0) ||
      !std::isfinite(thin_min_excess) || thin_smoothing_passes < 0 || !(thin_radius > 0) ||
      !std::isfinite(thin_radius) || !(thin_separation >= 0) || !std::isfinite(thin_separation))
    throw InvalidInputError("orientation parity: thin_spread_ratio must be finite and >= 1, thin_min_excess and "
                            "thin_separation finite and >= 0, thin_radius finite and > 0 and thin_smoothing_passes "
                            ">= 0, got " + std::to_string(thin_spread_ratio) + ", " + std::to_string(thin_min_excess) +
                            ", " + std::to_string(thin_separation) + ", " + std::to_string(thin_radius) + " and " +
                            std::to_string(thin_smoothing_passes));
}

int parity_vote(const DiscScene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double gap) {
  const int plus = scene.crossings(p, n, gap) & 1, minus = scene.crossings(p, -n, gap) & 1;
  if (plus == 0 && minus == 1) return 1;
  if (plus == 1 && minus == 0) return -1;
  return 0;
}

ParityCheckResult check_patch_signs(const Points& P, double delta, const std::vector<int>& patch, std::size_t np,
                                    const RayParityParams& pp, Points& S, const ThinSheetInput* thin) {
  if (thin && (thin->nb.size() != static_cast<std::size_t>(P.rows()) || thin->input.rows() != P.rows()))
    throw InvalidInputError("check_patch_signs: the thin-sheet neighbourhoods and input positions differ in size from P");
  ParityCheckResult res;
  res.ran = true;
  std::vector<std::vector<int>> members(np);
  for (std::size_t i = 0; i < patch.size(); ++i) members[static_cast<std::size_t>(patch[i])].push_back(static_cast<int>(i));
  std::vector<int> sample;
  std::vector<int> sample_patch;
  const auto k_max = static_cast<std::size_t>(pp.rays_per_patch);
  for (std::size_t k = 0; k < np; ++k) {
    const std::size_t m = members[k].size(), take = std::min(m, k_max);
    for (std::size_t t = 0; t < take; ++t) {
      sample.push_back(members[k][(2 * t + 1) * m / (2 * take)]);
      sample_patch.push_back(static_cast<int>(k));
    }
  }
  const DiscScene scene(P, S, pp.disc_radius * delta);
  const double gap = pp.gap * delta;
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
  if (res.decided_fraction < pp.min_decided_fraction) {
    log_debug("orient_normals_patches: parity check skipped, ", res.decided_fraction,
              " of the rays decided (open surface?)");
    return res;
  }
  // Patches whose decided points mostly say inward flip; where the minority is at least
  // mixed_fraction of them, the patch joins two sheets (a thin wedge or plate), and every one of
  // its points takes the sign its own rays give (undecided points keep the patch's).
  std::vector<char> flip(np, 0);
  std::vector<int> mixed_points;
  for (std::size_t k = 0; k < np; ++k) {
    if (decided[k] < pp.min_decided) continue;
    const int in = inward[k], out = decided[k] - inward[k];
    if (static_cast<double>(in) >= pp.majority * decided[k]) {
      flip[k] = 1;
      ++res.flipped_patches;
      res.flipped_points += static_cast<int>(members[k].size());
    }
    if (static_cast<double>(std::min(in, out)) >= pp.mixed_fraction * decided[k]) {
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
  if (thin && pp.thin_sheets) thin_sheet_signs(scene, P, delta, pp, *thin, S, res);
  return res;
}

}  // namespace rfeps::pipeline
