#include "acquisition/acquisition.h"
#include "analytic_shapes.h"
#include "core/spacing.h"
#include "eval/closest_point.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "pipeline/consolidate.h"
#include "pipeline/outlier_removal.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <random>
#include <string>

namespace rfeps::pipeline {
namespace {

using nlohmann::json;

const char* const kShapes[] = {"cube", "block", "lbracket", "cylinder", "sphere", "wedge30", "wedge90", "wedge150"};

// Removed share of the surface points and of the outliers of an acquired cloud with Gaussian noise.
struct Rates {
  double clean = 0, outliers = 0;
  double far_outliers = 1;  ///< removed share of the outliers farther than 2 delta + 6 sigma from the surface
};
Rates rates(const std::string& shape, double noise, const std::string& acquisition, std::size_t n) {
  const TriangleMesh mesh = gt::make_shape(shape).mesh;
  const acquisition::AcquiredCloud a =
      acquisition::acquire(mesh, n, acquisition::parse_acquisition(json::parse(acquisition), "t"), 3);
  Points P = a.cloud.P;
  const double sigma = gt::noise_sigma(noise, mesh.V);
  if (noise > 0) gt::add_gaussian_noise(P, sigma, 4);
  const OutlierRemovalResult r = find_outliers(P);
  std::size_t in = 0, in_removed = 0, out = 0, out_removed = 0, far = 0, far_removed = 0;
  const std::vector<double> dist = eval::ClosestPointIndex(mesh).distances(P);
  const double delta = average_spacing(a.cloud.P);
  for (std::size_t i = 0; i < r.outlier.size(); ++i) {
    if (a.outlier[i]) {
      ++out;
      out_removed += r.outlier[i];
      if (dist[i] > 2 * delta + 6 * sigma) {
        ++far;
        far_removed += r.outlier[i];
      }
    } else {
      ++in;
      in_removed += r.outlier[i];
    }
  }
  return {in ? double(in_removed) / double(in) : 0.0, out ? double(out_removed) / double(out) : 1.0,
          far ? double(far_removed) / double(far) : 1.0};
}

TEST(OutlierRemoval, RemovesNoCleanPointsOfTheBuiltInShapes) {
  for (const char* s : kShapes)
    for (double noise : {0.0, 0.005, 0.01}) {
      const Rates r = rates(s, noise, R"({"kind": "uniform"})", 20000);
      EXPECT_LT(r.clean, 0.01) << s << " noise " << noise;
      std::printf("%-9s noise %.3f: clean removed %.4f%%\n", s, noise, 100 * r.clean);
    }
}

// Uniform outliers in the bounding box (issue 23: >= 95% of them removed at 5%). Without noise,
// >= 95% of all of them: only those within a band of 4 x 0.02 of the neighbours' spacing around
// a face are left (the cube at 50K points puts 2.6% of its outliers there). With noise, those
// within a few sigma of the surface are surface points to any local test (at 0.25%, 20% of the
// cube's within 3 sigma); >= 99% of the ones farther than 2 delta + 6 sigma (delta the spacing).
TEST(OutlierRemoval, RemovesUniformOutliersAtFivePercent) {
  for (const char* s : kShapes)
    for (double noise : {0.0, 0.0025}) {
      const Rates r = rates(s, noise, R"({"kind": "outliers", "fraction": 0.05})", 50000);
      if (noise == 0) {
        EXPECT_GE(r.outliers, 0.95) << s;
      }
      EXPECT_GE(r.far_outliers, 0.99) << s << " noise " << noise;
      EXPECT_LT(r.clean, 0.001) << s << " noise " << noise;
      std::printf("%-9s noise %.4f: outliers removed %.2f%% (beyond 2 delta + 6 sigma %.2f%%), clean %.4f%%\n", s, noise,
                  100 * r.outliers, 100 * r.far_outliers, 100 * r.clean);
    }
}

// Outliers near the surface (within 2% of the diagonal, a few spacings at 50K points): the plane
// test, not the score test, finds them; those within about a spacing stay (67-84% removed).
TEST(OutlierRemoval, RemovesOutliersNearTheSurface) {
  for (const char* s : {"cube", "block", "wedge30", "sphere"}) {
    const Rates r = rates(s, 0.0, R"({"kind": "outliers", "fraction": 0.05, "mode": "near"})", 50000);
    EXPECT_GE(r.outliers, 0.6) << s;  // the test before the robust planes: 19-32%
    EXPECT_GE(r.far_outliers, 0.95) << s;
    EXPECT_LT(r.clean, 0.001) << s;
    std::printf("%-9s near outliers removed %.2f%% (beyond 2 delta %.2f%%), clean %.4f%%\n", s, 100 * r.outliers,
                100 * r.far_outliers, 100 * r.clean);
  }
}

// Two outliers a spacing apart, 2.5 spacings above a face, are each other's neighbours: each one
// tilts the least-squares plane of the other's neighbourhood towards itself (the plane test
// before the robust planes kept most such pairs: 63 of the 80 found). Both go; of the face, at
// most the one point that the spacing test (6) takes, whose plane leans towards a pair.
TEST(OutlierRemoval, RemovesPairsOfOutliersThatAreNeighbours) {
  const test::AnalyticShape box = test::box({-0.5, -0.5, -0.05}, {0.5, 0.5, 0.05});
  const gt::SurfaceSamples smp = gt::sample_surface(box.mesh, 30000, 7);
  const double delta = average_spacing(smp.P);
  const int pairs = 40;
  Points P(smp.P.rows() + 2 * pairs, 3);
  P.topRows(smp.P.rows()) = smp.P;
  for (int k = 0; k < pairs; ++k) {
    const double x = -0.4 + 0.8 * (k % 8) / 7.0, y = -0.4 + 0.8 * (k / 8) / 4.0;
    P.row(smp.P.rows() + 2 * k) << x, y, 0.05 + 2.5 * delta;
    P.row(smp.P.rows() + 2 * k + 1) << x + delta, y, 0.05 + 2.5 * delta;
  }
  const OutlierRemovalResult r = find_outliers(P);
  std::size_t clean = 0, found = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) (i < smp.P.rows() ? clean : found) += r.outlier[static_cast<std::size_t>(i)];
  EXPECT_EQ(found, static_cast<std::size_t>(2 * pairs));
  EXPECT_LE(clean, 1u);
}

// Thin plates and walls (issue 20's parts), with 500 uniform outliers in [-0.6, 0.6]^3 so that
// the robust-plane test counts: a rim narrower than a neighbourhood, where every neighbour's plane is
// one of the faces beside it, and two sheets closer than a neighbourhood. At most 8 of the 50K
// surface points go (without step (5) of find_outliers, up to 23 of them went).
TEST(OutlierRemoval, KeepsTheRimsOfThinPlatesAndThinWalls) {
  const double delta = 0.0065;  // the spacing of 50K points on the 1 x 1 plate (area ~2)
  for (double t : {1.0, 2.0, 3.0}) {
    const test::AnalyticShape plate = test::box({-0.5, -0.5, 0.0}, {0.5, 0.5, t * delta});
    const test::AnalyticShape hollow = test::hollow_box({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, t * 0.01);
    for (const test::AnalyticShape* shape : {&plate, &hollow})
      for (double noise : {0.0, 0.001}) {
        const test::SampledShape smp = test::sample(*shape, 50000, noise, 11);
        const Eigen::Index m = 500;
        Points P(smp.cloud.P.rows() + m, 3);
        P.topRows(smp.cloud.P.rows()) = smp.cloud.P;
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (Eigen::Index i = 0; i < m; ++i)
          for (int d = 0; d < 3; ++d) P(smp.cloud.P.rows() + i, d) = -0.6 + 1.2 * u(rng);
        const OutlierRemovalResult r = find_outliers(P);
        EXPECT_TRUE(r.plane_test);
        std::size_t clean = 0;
        for (Eigen::Index i = 0; i < smp.cloud.P.rows(); ++i) clean += r.outlier[static_cast<std::size_t>(i)];
        EXPECT_LE(clean, 8u) << shape->name << " " << t << " noise " << noise;
        std::printf("%-10s wall %.0f: noise %.3f clean removed %zu (of the outliers %zu)\n", shape->name.c_str(), t, noise,
                    clean, r.removed - clean);
      }
  }
}

// The robust-plane test counts where the data has outliers (kOutlierPresence): not on the built-in
// block sampled clean or at 0.5 / 1% noise, on it with 1% of uniform outliers.
TEST(OutlierRemoval, ThePlaneTestCountsWhereTheDataHasOutliers) {
  for (double noise : {0.0, 0.005, 0.01}) {
    const TriangleMesh mesh = gt::make_shape("block").mesh;
    for (const char* kind : {R"({"kind": "uniform"})", R"({"kind": "outliers", "fraction": 0.01})"}) {
      const acquisition::AcquiredCloud a =
          acquisition::acquire(mesh, 50000, acquisition::parse_acquisition(json::parse(kind), "t"), 3);
      Points P = a.cloud.P;
      if (noise > 0) gt::add_gaussian_noise(P, gt::noise_sigma(noise, mesh.V), 4);
      const OutlierRemovalResult r = find_outliers(P);
      const bool outliers = std::string(kind).find("outliers") != std::string::npos;
      EXPECT_EQ(r.plane_test, outliers) << kind << " noise " << noise << ": " << r.plane_flagged << " flagged";
      std::printf("block noise %.3f %s: plane test %d, %zu flagged by it, %zu removed\n", noise, outliers ? "1% outliers" : "clean",
                  int(r.plane_test), r.plane_flagged, r.removed);
    }
  }
}

TEST(OutlierRemoval, UnevenDensityIsNotMistakenForOutliers) {
  for (const char* s : {"cube", "block"}) {
    const Rates axis = rates(s, 0.0, R"({"kind": "density", "mode": "axis", "ratio": 10})", 20000);
    const Rates patches = rates(s, 0.0, R"({"kind": "density", "mode": "patches", "ratio": 10})", 20000);
    EXPECT_LT(axis.clean, 0.01) << s;
    EXPECT_LT(patches.clean, 0.01) << s;
    std::printf("%-9s density ratio 10: clean removed axis %.4f%%, patches %.4f%%\n", s, 100 * axis.clean, 100 * patches.clean);
  }
}

TEST(OutlierRemoval, DeterministicAcrossThreadsAndOffRestoresThePaper) {
  const TriangleMesh mesh = gt::make_shape("block").mesh;
  const acquisition::AcquiredCloud a =
      acquisition::acquire(mesh, 8000, acquisition::parse_acquisition(json::parse(R"({"kind": "outliers"})"), "t"), 1);
  omp_set_num_threads(1);
  const OutlierRemovalResult r1 = find_outliers(a.cloud.P);
  omp_set_num_threads(2);
  const OutlierRemovalResult r2 = find_outliers(a.cloud.P);
  EXPECT_EQ(r1.outlier, r2.outlier);
  EXPECT_GT(r1.removed, 0u);
  // In the consolidation: the removed points are gone, the rows of the rest are recorded.
  PointCloud c;
  c.P = a.cloud.P;
  ConsolidationParams p;
  const ConsolidationResult on = consolidate(c, p);
  EXPECT_EQ(on.outliers_removed, r1.removed);
  EXPECT_EQ(on.kept_rows.size(), 8000u - r1.removed);
  EXPECT_EQ(on.input_points, 8000u);
  std::size_t labelled = 0;
  for (auto l : on.cloud.labels) labelled += l != static_cast<std::uint8_t>(PointLabel::EdgePoint);
  EXPECT_EQ(labelled, 8000u - r1.removed);
  p.outliers.mode = OutlierMode::Off;
  const ConsolidationResult off = consolidate(c, p);
  EXPECT_EQ(off.outliers_removed, 0u);
  EXPECT_LT(off.outlier_threshold, 0.0);
  EXPECT_TRUE(off.kept_rows.empty());
}

}  // namespace
}  // namespace rfeps::pipeline
