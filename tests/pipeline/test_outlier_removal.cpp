#include "acquisition/acquisition.h"
#include "core/spacing.h"
#include "eval/closest_point.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "pipeline/consolidate.h"
#include "pipeline/outlier_removal.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>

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

// Uniform outliers in the bounding box: the ones farther than 2 delta + 6 sigma from the surface
// (delta the spacing, sigma the Gaussian noise) are removed (>= 95%). Closer ones are within the
// sampling and the noise of the surface itself, where no local test tells them from surface
// points, and the box of a convex part puts many there (the cube at 50K points: 13% of its
// outliers removed are within 2 delta when clean; 20% not removed at 0.25% noise).
TEST(OutlierRemoval, RemovesUniformOutliersAtFivePercent) {
  for (const char* s : kShapes)
    for (double noise : {0.0, 0.0025}) {
      const Rates r = rates(s, noise, R"({"kind": "outliers", "fraction": 0.05})", 50000);
      EXPECT_GE(r.far_outliers, 0.95) << s << " noise " << noise;
      EXPECT_LT(r.clean, 0.01) << s << " noise " << noise;
      std::printf("%-9s noise %.4f: outliers removed %.2f%% (beyond 2 delta + 6 sigma %.2f%%), clean %.4f%%\n", s, noise,
                  100 * r.outliers, 100 * r.far_outliers, 100 * r.clean);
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
