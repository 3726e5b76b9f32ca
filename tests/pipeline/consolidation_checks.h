#pragma once
// Shared figures of merit for the end-to-end consolidation tests.
#include "pipeline/consolidate.h"
#include "tests/pipeline/analytic_shapes.h"
#include "tests/pipeline/orientation_checks.h"

namespace rfeps::test {

struct ConsolidationFigures {
  pipeline::ConsolidationResult result;
  double within_01_delta = 0;  // fraction of generated edge points within 0.1 delta of a GT edge
  double covered = 0;          // fraction of GT edge length without a gap > 3 delta
  double largest_gap = 0;      // longest stretch of a GT edge without an edge point, units of delta
  double msd_in = 0, msd_out = 0;
  double orientation = 0;      // sign agreement of the step-1 normals, points farther than r from edges
  double precision = 0, recall = 0;  // edge zone vs "within r of a GT edge"
};

// `shape` sampled with n points, noise level `noise`, seed 7 (that of consolidation_figures).
inline ConsolidationFigures run_consolidation(const AnalyticShape& shape, std::size_t n, double noise,
                                              const pipeline::ConsolidationParams& params = {}) {
  const SampledShape s = sample(shape, n, noise, 7);
  PointCloud in;
  in.P = s.cloud.P;  // no input normals
  ConsolidationFigures f;
  f.result = pipeline::consolidate(in, params);
  const auto& r = f.result;
  // The input points that reached step 0 (outlier removal, pipeline/outlier_removal.h, may drop a
  // few): consolidated row i is input row row_of(i).
  const Eigen::Index np = r.kept_rows.empty() ? in.P.rows() : static_cast<Eigen::Index>(r.kept_rows.size());
  const auto row_of = [&](Eigen::Index i) { return r.kept_rows.empty() ? i : static_cast<Eigen::Index>(r.kept_rows[i]); };
  const Points E = r.cloud.P.bottomRows(r.cloud.P.rows() - np);
  std::size_t within = 0;
  for (Eigen::Index i = 0; i < E.rows(); ++i) within += distance_to_edges(s.shape, E.row(i).transpose()) <= 0.1 * r.delta;
  f.within_01_delta = E.rows() ? static_cast<double>(within) / static_cast<double>(E.rows()) : 0.0;
  f.covered = covered_fraction(s.shape, E, 0.5 * r.delta, 3.0 * r.delta);
  f.largest_gap = largest_edge_gap(s.shape, E, 0.5 * r.delta) / r.delta;
  f.msd_in = mean_squared_distance(s.shape, in.P);
  f.msd_out = mean_squared_distance(s.shape, r.cloud.P, 0, np);
  std::size_t agree = 0, counted = 0, tp = 0, fp = 0, fn = 0;
  for (Eigen::Index i = 0; i < np; ++i) {
    const Eigen::Index k = row_of(i);
    const double t = distance_to_edges(s.shape, s.cloud.P.row(k).transpose());
    if (t > r.radius) {
      ++counted;
      agree += r.step1_normals.row(i).dot(s.cloud.N.row(k)) > 0;
    }
    const bool truth = t <= r.radius, got = r.cloud.labels[static_cast<std::size_t>(i)] == 1;
    tp += truth && got;
    fp += !truth && got;
    fn += truth && !got;
  }
  f.orientation = counted ? static_cast<double>(agree) / static_cast<double>(counted) : 0.0;
  f.precision = tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 0.0;
  f.recall = tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 0.0;
  return f;
}

// The same on the tests' analytic shape `name` (analytic_shapes.h: "cube", "block" = the L-block,
// "wedgeD").
inline ConsolidationFigures run_consolidation(const std::string& name, std::size_t n, double noise,
                                              const pipeline::ConsolidationParams& params = {}) {
  return run_consolidation(by_name(name), n, noise, params);
}

}  // namespace rfeps::test
