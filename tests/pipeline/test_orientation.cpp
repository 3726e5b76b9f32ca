// Orientation of the step-1 normals (issue 4: >= 99.5% agree in sign with the GT normals at 0.5%
// noise): the patch/convexity orientation against the MST one, on every built-in shape.
#include "core/errors.h"
#include "pipeline/denoise.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/orient_normals.h"
#include "pipeline/pca_normals.h"
#include "tests/pipeline/orientation_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <omp.h>
#include <string>

namespace rfeps::pipeline {
namespace {

// The culled nearest-face query of the orientation oracle and of mean_squared_distance against
// the brute-force distance_to_mesh: same distance and the same face's normal, on shapes with few
// faces (cube), many (sphere) and curved walls (block), from noisy samples and far points.
TEST(AnalyticShapes, NearestFaceMatchesDistanceToMesh) {
  for (const char* name : {"cube", "sphere", "block"}) {
    const test::SampledShape s = test::sample(test::builtin_shape(name), 300, 0.02, 5);
    const test::NearestFace nearest(s.shape);
    for (Eigen::Index i = 0; i < s.cloud.P.rows(); ++i)
      for (double scale : {1.0, 3.0}) {
        const Eigen::Vector3d p = scale * s.cloud.P.row(i).transpose();
        Eigen::Vector3d n_fast = Eigen::Vector3d::Zero(), n_ref = Eigen::Vector3d::Zero();
        const double fast = nearest(p, &n_fast), ref = test::distance_to_mesh(s.shape, p, &n_ref);
        ASSERT_EQ(fast, ref) << name << " point " << i << " x" << scale;
        ASSERT_EQ(n_fast, n_ref) << name << " point " << i << " x" << scale;
      }
  }
}

struct Case {
  test::SampledShape s;
  NeighbourhoodResult nbr;
};

Case make_case(const std::string& shape, std::size_t n, double noise) {
  Case c{test::sample(test::builtin_shape(shape), n, noise, 7), {}};
  c.nbr = build_neighbourhoods(c.s.cloud.P, NeighbourhoodParams());
  return c;
}

test::OrientationBreakdown step1_breakdown(const Case& c, NormalOrientation method) {
  DenoiseParams dp;
  dp.orientation = method;
  const DenoiseResult d = denoise(c.s.cloud.P, c.nbr, dp);
  return test::orientation_breakdown(c.s.shape, c.s.cloud.P, d.N, c.s.cloud.N, c.nbr.delta);
}

void report(const std::string& what, const test::OrientationBreakdown& b) {
  std::printf("%-28s agree %.4f  flip %.4f  flip beyond 2 delta %.4f  inward %.4f  ambiguous %.4f\n", what.c_str(),
              b.agree_fraction(), b.flip_fraction(), b.flip_outside_fraction(), b.inward_fraction(),
              b.ambiguous_fraction());
}

// The MST orientation's failure on wedges whose base edges are acute (wedge90: 45 degrees,
// wedge30: 75 degrees; the PCA normals of the balls across such an edge blend the faces into a
// direction nearly tangent to both, through which sign(n_i . n_j) propagates to the inward side):
// a whole face comes out inward. 20K clean samples (wedge90 fails this way at 50K, see the report).
TEST(Orientation, MstFlipsWholeFacesOfWedgesPatchesDoNot) {
  for (const char* shape : {"wedge30"}) {
    const Case c = make_case(shape, 20000, 0.0);
    const test::OrientationBreakdown mst = step1_breakdown(c, NormalOrientation::Mst);
    const test::OrientationBreakdown patches = step1_breakdown(c, NormalOrientation::Patches);
    report(std::string(shape) + " clean, mst", mst);
    report(std::string(shape) + " clean, patches", patches);
    EXPECT_GT(mst.inward_fraction(), 0.1) << shape;  // measured 0.31: a whole face
    EXPECT_LT(patches.inward_fraction(), 0.001) << shape;  // measured 0.0003
  }
}

// Every built-in shape but wedge150, clean and at 0.5% noise, step 1 with the Patches orientation
// (20K samples; 50K in the long tests). The orientation error is the "inward" fraction: clear
// flips that no GT face within 2 delta supports (a clear flip n . g < -0.5 near an acute edge is
// usually the other face's correctly oriented normal: on wedge120 clean 2.2% clear flips, 0.08%
// inward). Bounds: clean, inward <= 0.1% (measured <= 0.09%, wedge60 and wedge120 the highest);
// 0.5% noise (sigma ~ 0.6-1 delta), inward < 1% on the wedges (measured 0.03-0.99%, wedge120 the
// highest) and <= 0.1% on the other shapes (measured <= 0.02%; with min_support 1 and
// the spanning tree block had 0.72%). wedge150 is left out:
// its 15-degree base edges are thinner than 2 delta over ~8 delta, the patches creep around them
// and a face came out inward already when clean (inward 20% at 20K; at 50K 42%, MST 45%). The
// ray-parity check repairs most of that (test_ray_parity.cpp; the long tests include wedge150).
class OrientationOnShape : public ::testing::TestWithParam<const char*> {};

TEST_P(OrientationOnShape, FewInwardClean) {
  const Case c = make_case(GetParam(), 20000, 0.0);
  const test::OrientationBreakdown b = step1_breakdown(c, NormalOrientation::Patches);
  report(std::string(GetParam()) + " clean", b);
  EXPECT_LE(b.inward_fraction(), 0.001);
}

TEST_P(OrientationOnShape, FewInwardAtHalfPercentNoise) {
  const Case c = make_case(GetParam(), 20000, 0.005);
  const test::OrientationBreakdown b = step1_breakdown(c, NormalOrientation::Patches);
  report(std::string(GetParam()) + " 0.5% noise", b);
  EXPECT_LT(b.inward_fraction(), 0.01);
  if (std::string(GetParam()).rfind("wedge", 0) != 0) {
    EXPECT_LE(b.inward_fraction(), 0.001);
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, OrientationOnShape,
                         ::testing::Values("cube", "block", "lbracket", "cylinder", "sphere", "wedge30", "wedge60",
                                           "wedge90", "wedge120"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

TEST(Orientation, PatchesIndependentOfTheThreadCountAndRepeatable) {
  const Case c = make_case("block", 8000, 0.005);
  const Points N0 = pca_normals(c.s.cloud.P, c.nbr.nb);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  Points A = N0;
  const PatchOrientationResult ra = orient_normals_patches(c.s.cloud.P, c.nbr.nb, A);
  omp_set_num_threads(2);
  Points B = N0, C = N0;
  const PatchOrientationResult rb = orient_normals_patches(c.s.cloud.P, c.nbr.nb, B);
  orient_normals_patches(c.s.cloud.P, c.nbr.nb, C);
  omp_set_num_threads(before);
  EXPECT_EQ(ra.patches, rb.patches);
  EXPECT_EQ(ra.components, 1);
  EXPECT_TRUE(A == B);
  EXPECT_TRUE(B == C);
  EXPECT_TRUE(ra.reference == rb.reference);
  // Only signs change.
  for (Eigen::Index i = 0; i < N0.rows(); ++i) ASSERT_NEAR(std::abs(A.row(i).dot(N0.row(i))), 1.0, 1e-12);
}

// A plate 4.8 delta thick at 0.5% noise (sigma 0.56 delta), the situation of CGAL's `part` (a
// wall ~4 delta thick at 50K): noise brings a few points of the two sides within r of each other
// and step 1 pulls them together, so that single neighbour pairs with parallel normal lines join
// the two sides into one patch, and one side comes out inward. Growing a patch into a point only
// when min(3, patch size) members are linked to it (min_support) keeps the sides apart.
// Measured (20K, seed 7), inward fraction: support 1 (the previous default) 0.478; support 3 with
// either propagation 0.0001 / 0.0000; MST 0.0057. At 3.9 delta all of them fail (~0.47); at
// 5.7 delta all succeed (all with the paper's fixed r = 2 delta). The noise-adaptive radius (the
// default) switches this input to balls of 3 delta; the orientation keeps the 2-delta balls
// (consolidate() passes them), because with 3-delta balls the sides join whatever the support.
// Measured, inward fraction with the adaptive radius: 0.0008 (2-delta orientation balls), 0.458
// (3-delta ones). All of these without the ray-parity check (rfeps-consolidation-9), which brings
// the two failures to 0.016 (support 1) and 0.024 (3-delta balls).
TEST(Orientation, PatchesKeepTheTwoSidesOfAThinPlateApart) {
  const double kThick = 0.05;  // 4.8 delta at 20K samples
  const test::AnalyticShape plate =
      test::box(Eigen::Vector3d(-0.5, -0.3, 0.0), Eigen::Vector3d(0.5, 0.3, kThick), "plate");
  const test::SampledShape s = test::sample(plate, 20000, 0.005, 7);
  NeighbourhoodParams fixed;
  fixed.noisy_radius = 0;
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, fixed);
  const NeighbourhoodResult adaptive = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  ASSERT_EQ(adaptive.radius, 3.0);
  ASSERT_EQ(adaptive.base_nb.size(), adaptive.nb.size());
  auto run = [&](bool parity) {
    DenoiseParams dp;
    dp.orientation = NormalOrientation::Patches;
    dp.patch_orientation.parity.enabled = parity;
    const DenoiseResult d = denoise(s.cloud.P, nbr.nb, nbr.delta, dp);
    return test::orientation_breakdown(plate, s.cloud.P, d.N, s.cloud.N, nbr.delta);
  };
  std::printf("plate thickness %.2f delta, sigma %.2f delta\n", kThick / nbr.delta,
              0.005 * std::sqrt(1.0 + 0.36 + kThick * kThick) / nbr.delta);
  const test::OrientationBreakdown joint = run(false);
  auto run_adaptive = [&](bool base, bool parity = false) {
    DenoiseParams dp;
    dp.patch_orientation.parity.enabled = parity;
    const DenoiseResult d = base ? denoise(s.cloud.P, adaptive, dp)
                                 : denoise(s.cloud.P, adaptive.nb, adaptive.delta, dp, Points(),
                                           adaptive.noise_sigma, nullptr);
    return test::orientation_breakdown(plate, s.cloud.P, d.N, s.cloud.N, adaptive.delta);
  };
  const test::OrientationBreakdown kept = run_adaptive(true), wide = run_adaptive(false);
  // The ray-parity check (RayParityParams, on by default) repairs the 3-delta balls' failure.
  const test::OrientationBreakdown wide_parity = run_adaptive(false, true), kept_parity = run_adaptive(true, true);
  DenoiseParams mp;
  mp.orientation = NormalOrientation::Mst;
  const DenoiseResult dm = denoise(s.cloud.P, nbr.nb, nbr.delta, mp);
  report("plate, mst", test::orientation_breakdown(plate, s.cloud.P, dm.N, s.cloud.N, nbr.delta));
  report("plate, patches (support 3, agglomerative)", joint);
  report("plate, adaptive radius, 2-delta orientation balls", kept);
  report("plate, adaptive radius, 3-delta orientation balls", wide);
  report("plate, adaptive, 3-delta balls, parity", wide_parity);
  report("plate, adaptive, 2-delta balls, parity", kept_parity);
  EXPECT_LT(joint.inward_fraction(), 0.001);
  EXPECT_LT(kept.inward_fraction(), 0.003);
  EXPECT_GT(wide.inward_fraction(), 0.1);
  // Measured: 0.0240 (what is left lies where step 1 pulled the two sides within a gap of each
  // other, which no ray can tell apart), 0.0008.
  EXPECT_LT(wide_parity.inward_fraction(), 0.03);
  EXPECT_LT(kept_parity.inward_fraction(), 0.003);
}

TEST(Orientation, PatchesSeparateComponentsAreEachOutward) {
  // Two cubes far apart: two components, each oriented outward.
  test::SampledShape a = test::sample(test::cube(), 6000, 0.0, 3);
  Points P(2 * a.cloud.P.rows(), 3), G(2 * a.cloud.P.rows(), 3);
  P.topRows(a.cloud.P.rows()) = a.cloud.P;
  P.bottomRows(a.cloud.P.rows()) = a.cloud.P.rowwise() + Eigen::RowVector3d(5, 0, 0);
  G.topRows(a.cloud.P.rows()) = a.cloud.N;
  G.bottomRows(a.cloud.P.rows()) = a.cloud.N;
  const NeighbourhoodResult nbr = build_neighbourhoods(P, NeighbourhoodParams());
  Points N = pca_normals(P, nbr.nb);
  const PatchOrientationResult r = orient_normals_patches(P, nbr.nb, N);
  EXPECT_EQ(r.components, 2);
  std::size_t agree = 0, counted = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d q = a.cloud.P.row(i % a.cloud.P.rows()).transpose();
    if (test::distance_to_edges(a.shape, q) < nbr.r) continue;  // blended PCA normals
    ++counted;
    agree += N.row(i).dot(G.row(i)) > 0;
  }
  EXPECT_EQ(agree, counted);
}

TEST(Orientation, PatchSizesAreChecked) {
  const test::SampledShape s = test::sample(test::cube(), 500, 0.0, 1);
  const NeighbourhoodResult nbr = build_neighbourhoods(s.cloud.P, NeighbourhoodParams());
  Points N = pca_normals(s.cloud.P, nbr.nb);
  Points short_N = N.topRows(10);
  EXPECT_THROW(orient_normals_patches(s.cloud.P, nbr.nb, short_N), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::pipeline
