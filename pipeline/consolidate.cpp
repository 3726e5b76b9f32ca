#include "pipeline/consolidate.h"

#include "core/errors.h"
#include "core/normalize.h"
#include "core/spatial_order.h"
#include "core/stopwatch.h"
#include "pipeline/resolution.h"

#include <algorithm>
#include <vector>

namespace rfeps::pipeline {

void ConsolidationParams::validate() const {
  neighbourhood.validate();
  denoise.validate();
  edge_zone.validate();
  normal_regularization.validate();
  refine_points.validate();
  edge_points.validate();
  perturbation.validate();
}

void renormalize_off_zone(const Points& P, const Neighbourhoods& nb, const std::vector<std::uint8_t>& in_zone,
                          double curvature_f, Points& N) {
  Points S = sharp_pca_normals(P, nb, curvature_f);
  orient_normals_like(N, S);
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (!in_zone[static_cast<std::size_t>(i)]) N.row(i) = S.row(i);
}

ConsolidationResult consolidate(const PointCloud& cloud, const ConsolidationParams& params,
                                const ProgressCallback& progress) {
  params.validate();
  cloud.validate("consolidate input");
  if (cloud.size() < params.neighbourhood.spacing_k + 1)
    throw InvalidInputError("consolidate: need at least " + std::to_string(params.neighbourhood.spacing_k + 1) +
                            " points, got " + std::to_string(cloud.size()));
  auto report = [&](double f) {
    if (progress && !progress(f)) throw Cancelled("consolidation cancelled");
  };
  // Before step 0 (our additions): the working resolution (resolution.h), then the outlier
  // removal (outlier_removal.h) on the points kept; the steps run on the points that pass both.
  const bool thin = params.neighbourhood.max_noise_ratio > 0;
  if (thin || params.outliers.mode == OutlierMode::Auto) {
    const Stopwatch sw;
    const auto select = [](const PointCloud& from, const std::vector<int>& rows) {
      PointCloud out;
      out.P = permute_rows(from.P, rows);
      out.N = permute_rows(from.N, rows);  // no normals stay none
      return out;
    };
    ResolutionResult wr;
    if (thin) wr = working_resolution(cloud.P, params.neighbourhood.max_noise_ratio);
    if (thin)
      log_info("working resolution (", sw.seconds(), " s): noise ", wr.noise.sigma, " = ", wr.ratio, " spacings (estimated on ",
               wr.noise.sample, " points); keeping ", wr.rows.empty() ? cloud.size() : static_cast<Eigen::Index>(wr.rows.size()), " of ",
               cloud.size(), " points");
    PointCloud sub;
    if (!wr.rows.empty()) sub = select(cloud, wr.rows);
    const PointCloud& c1 = wr.rows.empty() ? cloud : sub;
    OutlierRemovalResult o;
    bool remove = false;
    std::vector<int> rows;  // rows of c1 that pass
    if (params.outliers.mode == OutlierMode::Auto) {
      o = find_outliers(c1.P);
      remove = o.removed > 0 && c1.size() - static_cast<Eigen::Index>(o.removed) >= params.neighbourhood.spacing_k + 1;
      if (remove)
        for (Eigen::Index i = 0; i < c1.size(); ++i)
          if (!o.outlier[static_cast<std::size_t>(i)]) rows.push_back(static_cast<int>(i));
    }
    PointCloud kept;
    if (remove) kept = select(c1, rows);
    // The input rows of the points the steps see (empty: all, in order).
    std::vector<int> input_rows = wr.rows;
    if (remove) {
      input_rows = rows;
      if (!wr.rows.empty())
        for (int& k : input_rows) k = wr.rows[static_cast<std::size_t>(k)];
    }
    ConsolidationParams inner = params;
    inner.outliers.mode = OutlierMode::Off;
    inner.neighbourhood.max_noise_ratio = 0;
    const double t_pre = sw.seconds();
    ConsolidationResult r = consolidate(remove ? kept : c1, inner, progress);
    if (params.outliers.mode == OutlierMode::Auto) {
      r.outlier_threshold = o.threshold;
      r.outlier_plane_test = o.plane_test;
      r.outlier_plane_flagged = o.plane_flagged;
    }
    r.times.t0 += t_pre;
    if (thin) {
      r.resolution_noise_ratio = wr.ratio;
      r.resolution_noise_sigma = wr.noise.sigma;
      r.resolution_fraction = wr.fraction;
      r.resolution_kept = static_cast<std::size_t>(c1.size());
    }
    if (remove) r.outliers_removed = o.removed;
    if (!input_rows.empty()) {
      r.kept_rows = std::move(input_rows);
      r.input_points = static_cast<std::size_t>(cloud.size());
    }
    return r;
  }
  ConsolidationResult res;
  ConsolidationTimes& T = res.times;
  res.input_points = static_cast<std::size_t>(cloud.size());

  Similarity sim;
  Points P;
  Points N_sorted;          // the input normals in processing order
  std::vector<int> order;  // order[k] = input row processed k-th
  NeighbourhoodResult nbr;
  {
    ScopedTimer t(T.t0);
    sim = fit_normalization(cloud.P, Normalization::UnitCube);
    P = cloud.P;
    sim.apply(P);
    order = morton_order(P);
    P = permute_rows(P, order);
    N_sorted = permute_rows(cloud.N, order);
    nbr = build_neighbourhoods(P, params.neighbourhood);
  }
  const Points& input_normals = order.empty() ? cloud.N : N_sorted;
  res.delta_normalized = nbr.delta;
  res.delta = nbr.delta * sim.scale;
  res.radius = nbr.r * sim.scale;
  res.noise_sigma = nbr.noise_sigma >= 0 ? nbr.noise_sigma * sim.scale : -1.0;
  res.fallback_neighbourhoods = nbr.fallback_count;
  report(0.05);

  DenoiseResult d;
  {
    ScopedTimer t(T.t1);
    d = denoise(P, nbr, params.denoise, input_normals);
  }
  if (res.noise_sigma < 0 && d.noise_sigma >= 0) res.noise_sigma = d.noise_sigma * sim.scale;
  res.offsets_capped = d.offsets_capped;
  res.components = d.components;
  res.orientation_patches = d.patches;
  res.parity = d.parity;
  res.denoise_iterations = d.iterations;
  res.step1_normals = d.N;
  res.step1_points = d.P;
  report(0.45);

  const NormalPerturbationParams& pp = params.perturbation;
  if (pp.stage == PerturbationStage::BeforeEdgeZone) res.flipped_normals = perturb_normals(d.N, pp);

  EdgeZoneResult ez;
  {
    ScopedTimer t(T.t2);
    ez = edge_zone(d.P, d.N, nbr.nb, params.edge_zone);
  }
  res.edge_zone_points = ez.count;
  res.thin_rejected = ez.thin;
  report(0.6);

  NormalRegularizationResult nr;
  {
    ScopedTimer t(T.t3);
    NormalRegularizationParams nrp = params.normal_regularization;
    nrp.epsilon = params.edge_zone.epsilon;  // eq:three's epsilon is eq:edge_zone's
    nr = regularize_normals(d.P, d.N, nbr.nb, ez.in_zone, nrp, nbr.r);
  }
  report(0.65);

  RefinePointsResult rp;
  {
    ScopedTimer t(T.t4);
    rp = refine_points(d.P, nr.N, nbr.nb, nbr.delta, ez.in_zone, params.refine_points);
    if (params.renormalize_after_refinement)
      renormalize_off_zone(rp.P, nbr.nb, ez.in_zone, params.denoise.sharp_curvature_f, nr.N);
  }
  res.refine_iterations = rp.iterations;
  report(0.95);

  if (pp.stage == PerturbationStage::BeforeEdgePoints) res.flipped_normals = perturb_normals(nr.N, pp);

  EdgePointsResult ep;
  {
    ScopedTimer t(T.t5);
    ep = edge_points_step(rp.P, nr.N, nbr.nb, ez.in_zone, nbr.delta, nbr.r, params.edge_points);
  }
  res.edge_points = static_cast<std::size_t>(ep.P.rows());
  res.edge_points_dropped = ep.dropped;
  res.edge_points_filled = ep.filled;

  const Eigen::Index n = P.rows(), m = ep.P.rows();
  const bool filled = ep.fill_far_source.size() == static_cast<std::size_t>(m);
  if (!order.empty()) {  // back to the input order
    rp.P = unpermute_rows(rp.P, order);
    nr.N = unpermute_rows(nr.N, order);
    res.step1_normals = unpermute_rows(res.step1_normals, order);
    res.step1_points = unpermute_rows(res.step1_points, order);
    std::vector<std::uint8_t> zone(ez.in_zone.size());
    for (std::size_t k = 0; k < order.size(); ++k) zone[static_cast<std::size_t>(order[k])] = ez.in_zone[k];
    ez.in_zone = std::move(zone);
    for (std::size_t e = 0; e < static_cast<std::size_t>(m); ++e) {
      ep.source[e] = order[static_cast<std::size_t>(ep.source[e])];
      if (filled && ep.fill_far_source[e] >= 0) ep.fill_far_source[e] = order[static_cast<std::size_t>(ep.fill_far_source[e])];
    }
  }
  if (!order.empty() || filled) {
    // Edge points by their source's input row; the points fill_edge_gaps inserted after the
    // generated one, by the far end of their gap and their place in it: an order that depends on
    // neither the layout (the processing order) nor the threads.
    std::vector<int> by_source(static_cast<std::size_t>(m));
    for (std::size_t e = 0; e < by_source.size(); ++e) by_source[e] = static_cast<int>(e);
    std::stable_sort(by_source.begin(), by_source.end(), [&](int a, int b) {
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      if (ep.source[ua] != ep.source[ub]) return ep.source[ua] < ep.source[ub];
      if (!filled) return false;
      if (ep.fill_far_source[ua] != ep.fill_far_source[ub]) return ep.fill_far_source[ua] < ep.fill_far_source[ub];
      return ep.fill_step[ua] < ep.fill_step[ub];
    });
    ep.P = permute_rows(ep.P, by_source);
    ep.N = permute_rows(ep.N, by_source);
    std::vector<int> src(by_source.size());
    for (std::size_t e = 0; e < src.size(); ++e) src[e] = ep.source[static_cast<std::size_t>(by_source[e])];
    ep.source = std::move(src);
  }
  res.cloud.P.resize(n + m, 3);
  res.cloud.N.resize(n + m, 3);
  res.cloud.P.topRows(n) = rp.P;
  res.cloud.P.bottomRows(m) = ep.P;
  res.cloud.N.topRows(n) = nr.N;
  res.cloud.N.bottomRows(m) = ep.N;
  sim.invert(res.cloud.P);
  sim.invert(res.step1_points);
  res.cloud.labels.resize(static_cast<std::size_t>(n + m));
  for (Eigen::Index i = 0; i < n; ++i)
    res.cloud.labels[static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(ez.in_zone[static_cast<std::size_t>(i)] ? PointLabel::EdgeZone : PointLabel::OffEdge);
  for (Eigen::Index i = n; i < n + m; ++i)
    res.cloud.labels[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(PointLabel::EdgePoint);
  report(1.0);
  log_info("consolidate: ", n, " points, delta ", res.delta, ", ", ez.count, " in the edge zone, ", m,
           " edge points, ", T.total(), " s");
  return res;
}

}  // namespace rfeps::pipeline
