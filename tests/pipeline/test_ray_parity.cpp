// Ray parity against point discs (pipeline/ray_parity.h), step 3b of the Patches orientation:
// the grid traversal against a brute-force count, exact counts on a closed cube, an open sheet
// that decides nothing, the thin wedge whose inverted sheets it repairs; step 3c's thin sheets
// against the oracle floor and on an open box; the parameter checks.
#include "core/errors.h"
#include "pipeline/denoise.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/orient_normals.h"
#include "pipeline/pca_normals.h"
#include "pipeline/ray_parity.h"
#include "tests/pipeline/orientation_checks.h"

#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace rfeps::pipeline {
namespace {

// Every disc tested, no grid: the oracle of DiscScene::crossings (the same grouping of the hits,
// tested on its own in CrossingsGroupHitsByTheGap).
int brute_force_crossings(const Points& P, const Points& N, double radius, const Eigen::Vector3d& o,
                          const Eigen::Vector3d& d, double gap) {
  std::vector<double> hits;
  for (Eigen::Index j = 0; j < P.rows(); ++j) {
    const Eigen::Vector3d m = N.row(j).transpose(), q = P.row(j).transpose();
    const double den = d.dot(m);
    if (std::abs(den) < 1e-9) continue;
    const double t = (q - o).dot(m) / den;
    if (t > 0 && (o + t * d - q).squaredNorm() <= radius * radius) hits.push_back(t);
  }
  return count_crossings(hits, gap);
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

TEST(RayParity, GridCountsMatchBruteForce) {
  // A noisy sphere and a cube (flat sheets meeting at edges), rays from points of the box and
  // from the samples themselves, in random directions.
  for (const char* shape : {"sphere", "cube"}) {
    const test::SampledShape s = test::sample(test::builtin_shape(shape), 4000, 0.003, 3);
    const double radius = 0.03, gap = 0.02;
    const DiscScene scene(s.cloud.P, s.cloud.N, radius);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.55, 0.55);
    int nonzero = 0;
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector3d o = k % 2 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                                      : Eigen::Vector3d(s.cloud.P.row(k).transpose());
      const Eigen::Vector3d d = random_unit(rng);
      const int fast = scene.crossings(o, d, gap);
      ASSERT_EQ(fast, brute_force_crossings(s.cloud.P, s.cloud.N, radius, o, d, gap)) << shape << " ray " << k;
      nonzero += fast > 0;
    }
    EXPECT_GT(nonzero, 100) << shape;  // the rays do cross the surface
  }
}

TEST(RayParity, CrossingsGroupHitsByTheGap) {
  std::vector<double> none;
  EXPECT_EQ(count_crossings(none, 0.1), 0);
  // The own sheet (chained to t = 0), then two sheets; unsorted input.
  std::vector<double> hits{0.52, 0.05, 0.12, 0.5, 0.95, 0.58, 1.0};
  EXPECT_EQ(count_crossings(hits, 0.1), 2);
  EXPECT_TRUE(std::is_sorted(hits.begin(), hits.end()));
  // A first hit beyond the gap is a crossing; a wider gap merges everything.
  std::vector<double> far{0.3, 0.35};
  EXPECT_EQ(count_crossings(far, 0.1), 1);
  std::vector<double> all{0.05, 0.5, 0.95};
  EXPECT_EQ(count_crossings(all, 0.5), 0);
}

TEST(RayParity, ClosedCubeCountsAndVotes) {
  const test::SampledShape s = test::sample(test::builtin_shape("cube"), 20000, 0.0, 5);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  const double delta = nbr.delta;
  // Discs of 2 delta leave no hole in a face (of 1.5 delta, ~0.1% of a randomly sampled face is
  // uncovered: ray 107 below leaves through a point 1.52 delta from the nearest sample).
  const DiscScene scene(s.cloud.P, s.cloud.N, 2 * delta);
  // From the centre every ray that leaves the cube away from its edges crosses the surface once
  // (near an edge the discs of the adjacent face stick out beyond it and may count again).
  std::mt19937_64 rng(2);
  int tested = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d d = random_unit(rng);
    const Eigen::Vector3d exit = d * (0.5 / d.cwiseAbs().maxCoeff());
    if (test::distance_to_edges(s.shape, exit) < 3 * delta) continue;
    ++tested;
    ASSERT_EQ(scene.crossings(Eigen::Vector3d::Zero(), d, delta), 1) << k;
  }
  EXPECT_GT(tested, 200);
  // From the samples: the outward normal votes +1, the inward one -1 (away from the edges,
  // where a ray may run along the adjacent face).
  std::size_t far = 0, right = 0, wrong = 0;
  for (Eigen::Index i = 0; i < s.cloud.P.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.P.row(i).transpose(), n = s.cloud.N.row(i).transpose();
    if (test::distance_to_edges(s.shape, p) < 2 * delta) continue;
    ++far;
    const int out = parity_vote(scene, p, n, delta), in = parity_vote(scene, p, -n, delta);
    right += out == 1 && in == -1;
    wrong += out == -1 || in == 1;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GE(static_cast<double>(right), 0.99 * static_cast<double>(far));
}

TEST(RayParity, AnOpenSheetDecidesNothing) {
  // A square sheet: no ray from it crosses anything, so no point is decided and
  // orient_normals_patches leaves the signs to the patch votes.
  const int m = 60;
  Points P(m * m, 3), N(m * m, 3);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      P.row(a * m + b) << a / double(m), b / double(m), 0.0;
      N.row(a * m + b) << 0, 0, 1;
    }
  const DiscScene scene(P, N, 1.5 / m);
  for (Eigen::Index i = 0; i < P.rows(); i += 37)
    EXPECT_EQ(parity_vote(scene, P.row(i).transpose(), N.row(i).transpose(), 1.0 / m), 0);
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  Points Nc = N;
  const PatchOrientationResult r = orient_normals_patches(P, nbr.nb, Nc, PatchOrientationParams(), nbr.delta);
  EXPECT_TRUE(r.parity.ran);
  EXPECT_EQ(r.parity.decided_fraction, 0.0);
  EXPECT_EQ(r.parity.flipped_patches, 0);
  EXPECT_EQ(r.parity.flipped_points, 0);
}

// wedge150 at 0.5% noise: its 15-degree base edges are thinner than the ball radius over ~10
// delta, a patch creeps from the base around them and a large part of the slanted faces comes
// out inward. The rays see the two sheets wherever step 1 left them apart. Measured (20K, seed 7,
// inward fraction of the step-1 normals): parity off 0.361, on 0.072.
TEST(RayParity, RepairsTheInvertedSheetsOfAThinWedge) {
  const test::SampledShape s = test::sample(test::builtin_shape("wedge150"), 20000, 0.005, 7);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  double inward[2];
  for (int on = 0; on < 2; ++on) {
    DenoiseParams dp;
    dp.patch_orientation.parity.enabled = on == 1;
    dp.patch_orientation.parity.thin_sheets = false;  // step 3b alone (with 3c: 0.030)
    const DenoiseResult d = denoise(s.cloud.P, nbr, dp);
    inward[on] = test::orientation_breakdown(s.shape, s.cloud.P, d.N, s.cloud.N, nbr.delta).inward_fraction();
  }
  std::printf("wedge150 20K 0.5%%: inward fraction parity off %.4f, on %.4f\n", inward[0], inward[1]);
  EXPECT_GT(inward[0], 0.1);
  EXPECT_LT(inward[1], 0.5 * inward[0]);
}

// Step 3c near thin creases: where step 1 pulled the two sheets of a 15-degree crease together the
// rays decide nothing, and the side of the local mid-surface is the best sign the positions give.
// The floor of any method is the fraction of points nearer a GT face that opposes their own
// (oracle_flip_outside). Measured (20K, seed 7, 0.5%, clear flips beyond 2 delta, off -> on):
// wedge150 0.1570 -> 0.0804 (floor 0.0241; rfeps-consolidation-10's rule: 0.1057); wedge120
// 0.0229 -> 0.0229 (floor 0.0045; 16 points signed): the band along its 30-degree creases, where
// the sheets part linearly, does not pass the two-sheet test (rfeps-10's rule: 0.0062). Asserted:
// wedge150 off above twice the floor and on under 0.7 times off; wedge120 not worse.
TEST(RayParity, ThinSheetsTakeTheirSideOfTheMidSurface) {
  for (const char* shape : {"wedge120", "wedge150"}) {
    const test::SampledShape s = test::sample(test::builtin_shape(shape), 20000, 0.005, 7);
    const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
    test::OrientationBreakdown b[2];
    int thin_points = 0;
    for (int on = 0; on < 2; ++on) {
      DenoiseParams dp;
      dp.patch_orientation.parity.thin_sheets = on == 1;
      const DenoiseResult d = denoise(s.cloud.P, nbr, dp);
      b[on] = test::orientation_breakdown(s.shape, s.cloud.P, d.N, s.cloud.N, nbr.delta);
      if (on) thin_points = d.parity.thin_points;
      else EXPECT_EQ(d.parity.thin_points, 0);
    }
    const double floor = b[0].oracle_flip_outside_fraction();
    std::printf("%s 20K 0.5%%: flips beyond 2 delta, thin sheets off %.4f, on %.4f (%d thin points); floor %.4f\n",
                shape, b[0].flip_outside_fraction(), b[1].flip_outside_fraction(), thin_points, floor);
    EXPECT_GT(floor, 0.0);
    EXPECT_GT(b[0].flip_outside_fraction(), 2.0 * floor) << shape;
    if (std::string(shape) == "wedge150") {
      EXPECT_GT(thin_points, 1000);
      EXPECT_LT(b[1].flip_outside_fraction(), 0.7 * b[0].flip_outside_fraction());
    } else {
      EXPECT_LE(b[1].flip_outside_fraction(), b[0].flip_outside_fraction() + 0.001);
    }
  }
}

// A closed box whose walls (about 2 delta thick) are thinner than the balls: step 1 pulls the two
// sheets of every wall together, and without step 3c about half of the normals point into the wall.
// The wall test (the kurtosis of the offsets) and the parity beyond the two sheets give each
// point the side its input position lies on, and the second solve of side_aware keeps them apart.
// Measured (20K, seed 7; wall 1.97 / 1.78 delta), clear flips beyond 2 delta off -> on: 0.5% noise
// 0.456 -> 0.013 (floor 0.002), 1% 0.465 -> 0.163 (floor 0.071: the sheets are 1.4 sigma apart);
// mean squared distance of step 1's points to the GT / delta^2: 0.647 -> 0.033, 0.507 -> 0.132.
TEST(RayParity, ThinSheetsOfAHollowBox) {
  const test::AnalyticShape shell =
      test::hollow_box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), 0.05, "shell");
  for (const double noise : {0.005, 0.01}) {
    const test::SampledShape s = test::sample(shell, 20000, noise, 7);
    const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
    test::OrientationBreakdown b[2];
    int thin_points = 0;
    double msd[2];
    for (int on = 0; on < 2; ++on) {
      DenoiseParams dp;
      dp.patch_orientation.parity.thin_sheets = on == 1;
      const DenoiseResult d = denoise(s.cloud.P, nbr, dp);
      b[on] = test::orientation_breakdown(shell, s.cloud.P, d.N, s.cloud.N, nbr.delta);
      msd[on] = test::mean_squared_distance(shell, d.P);
      if (on) thin_points = d.parity.thin_points;
    }
    std::printf("hollow box 20K %.1f%% (wall %.2f delta): flips beyond 2 delta off %.4f, on %.4f (%d thin points, floor "
                "%.4f); mean squared distance / delta^2 off %.3f, on %.3f\n",
                100 * noise, 0.05 / nbr.delta, b[0].flip_outside_fraction(), b[1].flip_outside_fraction(), thin_points,
                b[1].oracle_flip_outside_fraction(), msd[0] / (nbr.delta * nbr.delta), msd[1] / (nbr.delta * nbr.delta));
    EXPECT_GT(b[0].flip_outside_fraction(), 0.2);
    EXPECT_GT(thin_points, 10000);
    EXPECT_LT(b[1].flip_outside_fraction(), std::max(0.02, (noise < 0.0075 ? 2.0 : 3.0) * b[1].oracle_flip_outside_fraction()));
    EXPECT_LT(msd[1], 0.5 * msd[0]);
  }
}

// A whole face of an open box has rays that escape both ways too, but one sheet: its points keep
// their (right) signs. Measured (20K, seed 7, 0.5%, clear flips beyond 2 delta): off 0.0000,
// on 0.0003 (rfeps-consolidation-10's rule: 0.0005, 0.0079 without its two-sheet condition).
TEST(RayParity, ThinSheetsLeaveTheFloorOfAnOpenBoxAlone) {
  test::SampledShape s = test::sample(test::builtin_shape("cube"), 20000, 0.005, 7);
  test::remove_top_faces(s);  // no lid
  const Points& P = s.cloud.P;
  const Points& G = s.cloud.N;
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  double flips[2];
  for (int on = 0; on < 2; ++on) {
    DenoiseParams dp;
    dp.patch_orientation.parity.thin_sheets = on == 1;
    const DenoiseResult d = denoise(P, nbr, dp);
    EXPECT_TRUE(d.parity.ran);
    flips[on] = test::orientation_breakdown(s.shape, P, d.N, G, nbr.delta).flip_outside_fraction();
  }
  std::printf("open box 20K 0.5%%: flips beyond 2 delta, thin sheets off %.4f, on %.4f\n", flips[0], flips[1]);
  EXPECT_LE(flips[1], flips[0] + 0.001);
}

// The votes are per ray and the flips applied in index order: the same signs on 1 and 2 threads,
// on an input where the check does flip (the raw noisy wedge150, PCA normals).
TEST(RayParity, IndependentOfTheThreadCount) {
  const test::SampledShape s = test::sample(test::builtin_shape("wedge150"), 20000, 0.005, 7);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  const Points N0 = pca_normals(s.cloud.P, nbr.nb);
  const int before = omp_get_max_threads();
  Points A = N0, B = N0;
  omp_set_num_threads(1);
  const PatchOrientationResult ra = orient_normals_patches(s.cloud.P, nbr.nb, A, PatchOrientationParams(), nbr.delta);
  omp_set_num_threads(2);
  const PatchOrientationResult rb = orient_normals_patches(s.cloud.P, nbr.nb, B, PatchOrientationParams(), nbr.delta);
  omp_set_num_threads(before);
  EXPECT_GT(ra.parity.flipped_points, 0);
  EXPECT_EQ(ra.parity.flipped_points, rb.parity.flipped_points);
  EXPECT_EQ(ra.parity.decided_fraction, rb.parity.decided_fraction);
  EXPECT_GT(ra.parity.thin_points, 0);
  EXPECT_EQ(ra.parity.thin_points, rb.parity.thin_points);
  EXPECT_EQ(ra.parity.thin_flipped, rb.parity.thin_flipped);
  EXPECT_TRUE(A == B);
}

TEST(RayParity, SizesAreChecked) {
  const Points P = Points::Zero(4, 3), N3 = Points::Zero(3, 3), N4 = Points::Zero(4, 3);
  EXPECT_THROW(DiscScene(P, N3, 0.1), InvalidInputError);
  EXPECT_THROW(DiscScene(P, N4, 0.0), InvalidInputError);
  EXPECT_THROW(DiscScene(P, N4, -1.0), InvalidInputError);
  // Step 3c's input positions must match P.
  const test::SampledShape s = test::sample(test::builtin_shape("cube"), 500, 0.0, 7);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  Points Nc = pca_normals(s.cloud.P, nbr.nb);
  const Points short_input = s.cloud.P.topRows(499);
  EXPECT_THROW(orient_normals_patches(s.cloud.P, nbr.nb, Nc, PatchOrientationParams(), nbr.delta, &short_input),
               InvalidInputError);
  const ThinSheetInput bad_thin{short_input};
  std::vector<int> patch(500, 0);
  EXPECT_THROW(check_patch_signs(s.cloud.P, nbr.delta, patch, 1, RayParityParams(), Nc, &bad_thin), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::pipeline
