// Accuracy and timing figures of the consolidation (paper steps 1-5) on analytic shapes:
//   consolidation_figures [N] [shapes,comma,separated] [noise levels,comma,separated] [JSON section]
//                         [hist] [seed=S]
// prints one line per (shape, noise): edge points' distance to the GT feature edges (in delta),
// coverage gap, mean squared distance to the GT surface before/after, orientation agreement of
// the step-1 normals with the GT normals (orient: n.g > 0; flip: n.g < -0.5; flipO: flips among
// the points farther than 2 delta from the GT curves; orcO: its oracle floor, the points farther
// than 2 delta whose nearest GT face opposes the face they were sampled from; inw: flips no GT face within 2 delta
// supports; amb: -0.5 <= n.g <= 0, see tests/pipeline/orientation_checks.h), edge-zone
// precision/recall against "within r of a GT edge", and per-stage times. With a 5th argument
// "hist", each line is followed by the clear flips by distance to the GT curves; "seed=S" samples
// with seed S instead of 7. A shape "open:NAME" is NAME without its faces whose outward normal is
// +z (open:cube is an open box).
#include "core/allocator.h"
#include "config/consolidation_json.h"
#include "pipeline/consolidate.h"
#include "gt/shapes.h"
#include "tests/pipeline/analytic_shapes.h"
#include "tests/pipeline/orientation_checks.h"

#include "bench/pipeline/figures_util.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace {
using rfeps::figures::quantile;
using rfeps::figures::split;
}  // namespace

int main(int argc, char** argv) {
  rfeps::tune_allocator();
  using namespace rfeps;
  const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 50000;
  const auto shapes = split(argc > 2 ? argv[2] : "cube,block,wedge60,wedge120");
  const auto levels = split(argc > 3 ? argv[3] : "0,0.0025,0.005,0.01");
  pipeline::ConsolidationParams params;
  if (argc > 4) params = config::consolidation_from_json(nlohmann::json::parse(argv[4]));
  bool hist = false;
  std::uint64_t seed = 7;
  for (int a = 5; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "hist") hist = true;
    else if (arg.rfind("seed=", 0) == 0) seed = std::stoull(arg.substr(5));
    else {
      std::fprintf(stderr, "consolidation_figures: unknown argument '%s' (hist | seed=S)\n", arg.c_str());
      return 2;
    }
  }
  std::printf("%-9s %6s %6s %6s %6s %8s %8s %8s %7s %7s %7s %7s %7s %7s %9s %9s %7s %6s %6s | %5s %5s %5s %5s %5s %5s %5s\n", "shape",
              "noise", "zone", "edge", "in.1d", "med/d", "p95/d", "gap/d", "orient", "flip", "flipO", "orcO", "inw", "amb", "msd_in", "msd_out", "msdE/d2",
              "prec", "rec", "T0", "T1", "T2", "T3", "T4", "T5", "tot");
  for (const auto& name : shapes)
    for (const auto& lv : levels) {
      const double level = std::stod(lv);
      // "open:NAME": NAME without the samples of its faces whose outward normal is +z (an open box
      // from the cube: rays from its floor escape through the missing lid).
      const bool open = name.rfind("open:", 0) == 0;
      test::SampledShape s = test::sample(test::builtin_shape(open ? name.substr(5) : name), n, level, seed);
      if (open) test::remove_top_faces(s);
      PointCloud in;
      in.P = s.cloud.P;
      const pipeline::ConsolidationResult r = pipeline::consolidate(in, params);
      const double delta = r.delta;
      const Eigen::Index np = in.P.rows();
      std::vector<double> de;
      std::size_t within = 0;
      double msde = 0;
      for (Eigen::Index i = np; i < r.cloud.P.rows(); ++i) {
        const double d = test::distance_to_edges(s.shape, r.cloud.P.row(i).transpose());
        de.push_back(d / delta);
        msde += d * d;
        if (d <= 0.1 * delta) ++within;
      }
      msde /= std::max<double>(1.0, static_cast<double>(de.size()));
      const Points E = r.cloud.P.bottomRows(r.cloud.P.rows() - np);
      const double gap = test::largest_edge_gap(s.shape, E, 0.5 * delta);
      const test::OrientationBreakdown ob = test::orientation_breakdown(s.shape, in.P, r.step1_normals, s.cloud.N, delta);
      const double msd_in = test::mean_squared_distance(s.shape, in.P);
      const double msd_out = test::mean_squared_distance(s.shape, r.cloud.P, 0, np);
      std::size_t tp = 0, fp = 0, fn = 0;
      for (Eigen::Index i = 0; i < np; ++i) {
        const bool truth = test::distance_to_edges(s.shape, in.P.row(i).transpose()) <= r.radius;
        const bool got = r.cloud.labels[static_cast<std::size_t>(i)] == 1;
        tp += truth && got;
        fp += !truth && got;
        fn += truth && !got;
      }
      const auto& T = r.times;
      std::printf("%-9s %6.4f %6zu %6zu %6.3f %8.4f %8.4f %8.2f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %9.3e %9.3e %7.4f %6.3f %6.3f | %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f %5.3f\n",
                  name.c_str(), level, r.edge_zone_points, r.edge_points,
                  de.empty() ? 0.0 : static_cast<double>(within) / static_cast<double>(de.size()), quantile(de, 0.5),
                  quantile(de, 0.95), gap / delta, ob.agree_fraction(), ob.flip_fraction(), ob.flip_outside_fraction(),
                  ob.oracle_flip_outside_fraction(), ob.inward_fraction(), ob.ambiguous_fraction(), msd_in,
                  msd_out, msde / (delta * delta), tp + fp ? double(tp) / double(tp + fp) : 0.0,
                  tp + fn ? double(tp) / double(tp + fn) : 0.0, T.t0, T.t1, T.t2, T.t3, T.t4, T.t5, T.total());
      if (hist)
        std::printf("  flips by distance to the GT curves / delta: [0,1) %zu  [1,2) %zu  [2,4) %zu  [4,8) %zu  >=8 %zu"
                    "  (of %zu points, %zu farther than 2 delta)\n",
                    ob.flip_by_distance[0], ob.flip_by_distance[1], ob.flip_by_distance[2], ob.flip_by_distance[3],
                    ob.flip_by_distance[4], ob.points, ob.outside);
      std::fflush(stdout);
    }
  return 0;
}
