// Reconstruction (steps 6-7) on analytic shapes: clean cube with exact edge points, a sphere
// without edge points, RPD vs RVD, and degenerate inputs.
#include "pipeline/reconstruct.h"
#include "recon_fixtures.h"
#include "analytic_shapes.h"
#include "pipeline/mesh_check.h"

#include "core/errors.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <limits>

using namespace rfeps;
using namespace rfeps::pipeline;

namespace {

/// Distance from p to the nearest GT cube edge.
double edge_distance(const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : test::cube_edges()) best = std::min(best, test::point_segment_distance(p, a, b));
  return best;
}

struct CubeRun {
  PointCloud cloud;
  double delta = 0;
  ReconstructionResult r;
};

const CubeRun& cube20k() {
  static const CubeRun run = [] {
    CubeRun c;
    c.cloud = test::cube_cloud(20000, 7, &c.delta);
    c.r = reconstruct(c.cloud, ReconstructionParams{});
    return c;
  }();
  return run;
}

}  // namespace

TEST(Reconstruct, CleanCubeIsClosedManifoldGenusZero) {
  const auto& run = cube20k();
  const auto& r = run.r;
  EXPECT_TRUE(r.valid) << "boundary " << r.check.boundary_edges << " nm-edges " << r.check.nonmanifold_edges
                       << " nm-vertices " << r.check.nonmanifold_vertices << " degenerate " << r.check.degenerate_faces;
  EXPECT_EQ(r.check.genus, 0);
  EXPECT_EQ(r.check.components, 1);
  EXPECT_NEAR(r.check.volume, 1.0, 0.01);
  EXPECT_GT(r.mesh.F.rows(), 20000);
  // Every output vertex is an input point, bit for bit.
  ASSERT_EQ(static_cast<Eigen::Index>(r.vertex_index.size()), r.mesh.V.rows());
  for (Eigen::Index v = 0; v < r.mesh.V.rows(); ++v)
    ASSERT_EQ(r.mesh.V.row(v), run.cloud.P.row(r.vertex_index[static_cast<std::size_t>(v)]));
  EXPECT_GT(r.spr_seconds, 0);
  EXPECT_GT(r.rpd_seconds, 0);
  EXPECT_NEAR(r.delta, run.delta, 0.2 * run.delta);  // automatic spacing, edge points included
}

TEST(Reconstruct, CleanCubeRecoversTheTwelveEdges) {
  const auto& r = cube20k().r;
  ASSERT_GE(r.features.size(), 12u);
  // Every feature vertex and every segment midpoint lies on a GT edge.
  double worst = 0;
  for (const auto& c : r.features.curves)
    for (Eigen::Index i = 0; i < c.rows(); ++i) {
      worst = std::max(worst, edge_distance(c.row(i).transpose()));
      if (i > 0) worst = std::max(worst, edge_distance(0.5 * (c.row(i) + c.row(i - 1)).transpose()));
    }
  EXPECT_LE(worst, 1e-9);
  // The feature lines cover every GT edge: 200 samples per edge all lie on a feature segment.
  int uncovered = 0;
  for (const auto& [a, b] : test::cube_edges())
    for (int s = 0; s <= 200; ++s) {
      const Eigen::Vector3d p = a + (b - a) * (s / 200.0);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& c : r.features.curves)
        for (Eigen::Index i = 1; i < c.rows(); ++i)
          best = std::min(best, test::point_segment_distance(p, c.row(i - 1).transpose(), c.row(i).transpose()));
      uncovered += best > 1e-9 ? 1 : 0;
    }
  EXPECT_EQ(uncovered, 0);
  EXPECT_NEAR(r.features.total_length(), 12.0, 1e-9);
  // The mesh has no triangle straddling a cube edge.
  EXPECT_EQ(test::straddling_faces(r.mesh), 0);
}

TEST(Reconstruct, PowerDiagramBeatsVoronoiOnFeatureAlignment) {
  const auto& run = cube20k();
  ReconstructionParams rvd;
  rvd.power.edge_weight = 0.0;  // paper's RVD ablation
  const ReconstructionResult v = reconstruct(run.cloud, rvd);
  EXPECT_TRUE(v.valid);
  const int rpd_straddle = test::straddling_faces(run.r.mesh);
  const int rvd_straddle = test::straddling_faces(v.mesh);
  EXPECT_GT(rvd_straddle, 200);  // the RVD cuts corners across the edges
  EXPECT_LT(rpd_straddle, rvd_straddle / 20);
  EXPECT_GT(run.r.dual_stats.hidden_points, 0);  // weighted edge points hide close neighbours
  EXPECT_EQ(v.dual_stats.hidden_points, 0);
}

TEST(Reconstruct, SmoothSphereWithoutEdgePoints) {
  const TriangleMesh sphere = test::icosphere(4);
  gt::SurfaceSamples s = gt::sample_surface(sphere, 15000, 3);
  PointCloud c;
  c.P = s.P;
  c.N = s.N;
  const ReconstructionResult r = reconstruct(c, ReconstructionParams{});
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.check.genus, 0);
  EXPECT_EQ(r.check.components, 1);
  EXPECT_TRUE(r.features.curves.empty());
  EXPECT_NEAR(r.check.volume, 4.0 / 3.0 * M_PI, 0.02 * 4.0 / 3.0 * M_PI);
}

TEST(Reconstruct, ResultDoesNotDependOnThreadCount) {
  PointCloud c = test::cube_cloud(4000, 11);
  const int old = omp_get_max_threads();
  omp_set_num_threads(1);
  const ReconstructionResult a = reconstruct(c, ReconstructionParams{});
  omp_set_num_threads(std::max(2, old));
  const ReconstructionResult b = reconstruct(c, ReconstructionParams{});
  omp_set_num_threads(old);
  EXPECT_EQ(a.mesh.F, b.mesh.F);
  EXPECT_EQ(a.mesh.V, b.mesh.V);
}

TEST(Reconstruct, DuplicatedPointsGiveAValidMesh) {
  PointCloud c = test::cube_cloud(3000, 5);
  PointCloud d;
  d.P.resize(2 * c.P.rows(), 3);
  d.N.resize(2 * c.P.rows(), 3);
  d.P << c.P, c.P;
  d.N << c.N, c.N;
  d.labels = c.labels;
  d.labels.insert(d.labels.end(), c.labels.begin(), c.labels.end());
  ReconstructionParams p;
  p.delta = 1.0 / 50;  // the automatic spacing would be 0-ish with every point doubled
  const ReconstructionResult r = reconstruct(d, p);
  EXPECT_TRUE(r.valid);
  EXPECT_GE(r.dual_stats.hidden_points, static_cast<int>(c.P.rows()));
}

TEST(Reconstruct, DegenerateInputsGiveClearErrors) {
  ReconstructionParams p;
  PointCloud empty;
  EXPECT_THROW(reconstruct(empty, p), InvalidInputError);
  PointCloud three;
  three.P.resize(3, 3);
  three.P << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  three.N = Points::Zero(3, 3);
  three.N.col(2).setOnes();
  EXPECT_THROW(reconstruct(three, p), InvalidInputError);
  PointCloud no_normals = test::cube_cloud(500, 1);
  no_normals.N.resize(0, 3);
  EXPECT_THROW(reconstruct(no_normals, p), InvalidInputError);
  PointCloud nan = test::cube_cloud(500, 1);
  nan.P(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(reconstruct(nan, p), InvalidInputError);
  PointCloud same;  // all points identical
  same.P = Points::Zero(50, 3);
  same.N = Points::Zero(50, 3);
  same.N.col(0).setOnes();
  EXPECT_THROW(reconstruct(same, p), InvalidInputError);
  ReconstructionParams bad;
  bad.power.edge_weight = -1;
  EXPECT_THROW(reconstruct(test::cube_cloud(500, 1), bad), InvalidInputError);
  bad = ReconstructionParams{};
  bad.base.depth = 20;
  EXPECT_THROW(reconstruct(test::cube_cloud(500, 1), bad), InvalidInputError);
}

TEST(Reconstruct, CoplanarPointsGiveAnErrorOrAValidMesh) {
  PointCloud c;
  const int n = 40;
  c.P.resize(n * n, 3);
  c.N.resize(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      c.P.row(i * n + j) << i / double(n), j / double(n), 0.0;
      c.N.row(i * n + j) << 0, 0, 1;
    }
  try {
    reconstruct(c, ReconstructionParams{});
    FAIL() << "coplanar input accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("coplanar"), std::string::npos) << e.what();
  }
  // Nearly coplanar (a thin slab of two parallel layers) is a real 3D input: valid or an error.
  PointCloud slab;
  slab.P.resize(2 * n * n, 3);
  slab.N.resize(2 * n * n, 3);
  slab.P << c.P, c.P;
  slab.N << c.N, -c.N;
  slab.P.bottomRows(n * n).col(2).setConstant(-0.05);
  try {
    const ReconstructionResult r = reconstruct(slab, ReconstructionParams{});
    EXPECT_TRUE(r.valid);
  } catch (const InvalidInputError& e) {
    SUCCEED() << e.what();
  }
}

TEST(Reconstruct, CancelledByProgressCallback) {
  PointCloud c = test::cube_cloud(500, 1);
  EXPECT_THROW(reconstruct(c, ReconstructionParams{}, [](double f) { return f < 0.4; }), Cancelled);
}


TEST(BaseSurface, ScreenedPoissonGeometryIsReproducible) {
  double delta = 0;
  PointCloud c = test::cube_cloud(4000, 11, &delta);
  BaseSurfaceParams p;
  p.threads = 1;
  const BaseSurfaceResult a = base_surface(c, p, delta);
  const BaseSurfaceResult b = base_surface(c, p, delta);
  EXPECT_EQ(a.mesh.V, b.mesh.V);
  EXPECT_EQ(a.mesh.F, b.mesh.F);
}

TEST(Reconstruct, TwoSeparateBoxesGiveTwoClosedComponents) {
  const PointCloud a = test::box_cloud({-0.5, -0.5, -0.5}, {-0.1, 0.5, 0.5}, 6000, 3);
  const PointCloud b = test::box_cloud({0.1, -0.3, -0.3}, {0.5, 0.3, 0.3}, 4000, 4);
  PointCloud c;
  c.P.resize(a.P.rows() + b.P.rows(), 3);
  c.N.resize(a.P.rows() + b.P.rows(), 3);
  c.P << a.P, b.P;
  c.N << a.N, b.N;
  c.labels = a.labels;
  c.labels.insert(c.labels.end(), b.labels.begin(), b.labels.end());
  const ReconstructionResult r = reconstruct(c, ReconstructionParams{});
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.check.components, 2);
  EXPECT_EQ(r.check.genus, 0);
  EXPECT_NEAR(r.check.volume, 0.4 + 0.4 * 0.6 * 0.6, 0.01);
  EXPECT_EQ(r.base_stats.removed_components, 0);
}

TEST(BaseSurface, CgalBackendReconstructsTheSphere) {
  gt::SurfaceSamples s = gt::sample_surface(test::icosphere(3), 3000, 9);
  PointCloud c;
  c.P = s.P;
  c.N = s.N;
  ReconstructionParams p;
  p.base.backend = PoissonBackend::CgalDelaunay;
  const ReconstructionResult r = reconstruct(c, p);
  EXPECT_GT(r.base_mesh.F.rows(), 100);
  EXPECT_GT(signed_volume(r.base_mesh.V, r.base_mesh.F), 0.9 * 4.0 / 3.0 * M_PI);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.check.genus, 0);
}

namespace {
/// Area-uniform samples (exact normals, seed 5) of the box [-0.5, 0.5]^3 hollowed to a wall `t` thick.
PointCloud hollow_box_cloud(double t, int n) {
  const test::AnalyticShape shell =
      test::hollow_box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), t, "shell");
  const gt::SurfaceSamples s = gt::sample_surface(shell.mesh, n, 5);
  PointCloud c;
  c.P = s.P;
  c.N = s.N;
  return c;
}
}  // namespace

// BaseSurfaceParams::depth 0 (automatic): thin_feature_fraction finds the points of a hollow box
// whose wall is thinner than the width asked for, and none on a solid box.
TEST(BaseSurface, ThinFeatureFractionOfAHollowAndASolidBox) {
  const PointCloud c = hollow_box_cloud(0.04, 20000);
  // Every point of the wall (all of them, but those within 0.1 of an edge whose ball sees the
  // perpendicular face too) has the other sheet 0.04 behind it.
  EXPECT_GT(thin_feature_fraction(c, 0.05, 0.1), 0.8);
  EXPECT_EQ(thin_feature_fraction(c, 0.03, 0.1), 0.0);  // thicker than asked
  const test::AnalyticShape solid = test::box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));
  const gt::SurfaceSamples t = gt::sample_surface(solid.mesh, 20000, 5);
  PointCloud d;
  d.P = t.P;
  d.N = t.N;
  EXPECT_EQ(thin_feature_fraction(d, 0.05, 0.1), 0.0);
  PointCloud bare;
  bare.P = c.P;
  EXPECT_THROW(thin_feature_fraction(bare, 0.05, 0.1), InvalidInputError);
}

// The automatic depth stays at 6 on a solid box and goes to 7 where the walls are thinner than
// two cells of depth 6 (a hollow box whose 0.03 wall is 1.7 cells of 1.1 / 64), which then comes out
// as its two closed sheets, but only where the cells of depth 7 (1.1 / 128 = 0.0086) are at least
// the spacing: 50K samples of the box are 0.011 apart, so the test passes a finer spacing too.
TEST(BaseSurface, AutomaticDepthFollowsThinWalls) {
  double delta = 0;
  PointCloud solid = test::cube_cloud(20000, 3, &delta);
  const BaseSurfaceResult a = base_surface(solid, BaseSurfaceParams{}, delta);
  EXPECT_EQ(a.depth, 6);
  const PointCloud c = hollow_box_cloud(0.03, 50000);
  const double d = average_spacing(c.P, 6);
  EXPECT_GT(d, 1.1 / 128);
  EXPECT_EQ(base_surface(c, BaseSurfaceParams{}, d).depth, 6);  // the sampling does not support 7
  const BaseSurfaceResult b = base_surface(c, BaseSurfaceParams{}, 0.008);
  EXPECT_EQ(b.depth, 7);
  EXPECT_GT(b.thin_fraction, -1.0);
  std::vector<int> comp;
  EXPECT_EQ(face_components(b.mesh.F, comp), 2);
  BaseSurfaceParams fixed;
  fixed.depth = 6;
  const BaseSurfaceResult f = base_surface(c, fixed, d);
  EXPECT_EQ(f.depth, 6);
  EXPECT_EQ(f.thin_fraction, -1.0);
}

// BaseSurfaceParams::thin_width: resolve_thin_features on two parallel square sheets t apart, as
// a wall (normals away from each other) and as a slot (towards each other), against a width W.
namespace {
PointCloud two_sheets(double t, bool wall, int m = 60) {
  PointCloud c;
  c.P.resize(2 * m * m, 3);
  c.N.resize(2 * m * m, 3);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      for (int k = 0; k < 2; ++k) {
        const Eigen::Index i = 2 * (a * m + b) + k;
        const double side = k == 0 ? 1.0 : -1.0;  // upper, lower sheet
        c.P.row(i) << a / double(m), b / double(m), 0.5 * side * t;
        c.N.row(i) << 0, 0, wall ? side : -side;
      }
  return c;
}
}  // namespace

TEST(BaseSurface, ResolveThinFeaturesWidensWallsAndSlotsToTheWidth) {
  const double t = 0.01, W = 0.05;  // sheets 0.6 of a spacing apart (1/60), width 3 spacings
  for (const bool wall : {true, false}) {
    const PointCloud c = two_sheets(t, wall);
    int moved = -1;
    const Points Q = resolve_thin_features(c, W, &moved);
    ASSERT_EQ(Q.rows(), c.P.rows());
    EXPECT_EQ(moved, c.P.rows());  // every ball (radius W) holds the other sheet: half its points
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      // Only z moves, by (W - t) / 2: the sheets end up W apart, each on its own side.
      EXPECT_EQ(Q(i, 0), c.P(i, 0));
      EXPECT_EQ(Q(i, 1), c.P(i, 1));
      EXPECT_NEAR(Q(i, 2), c.P(i, 2) > 0 ? 0.5 * W : -0.5 * W, 1e-12) << (wall ? "wall " : "slot ") << i;
    }
  }
  // Sheets already W or more apart stay as they are.
  for (const bool wall : {true, false}) {
    const PointCloud c = two_sheets(0.06, wall);
    int moved = -1;
    const Points Q = resolve_thin_features(c, W, &moved);
    EXPECT_EQ(moved, 0);
    EXPECT_EQ((Q - c.P).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(BaseSurface, ResolveThinFeaturesLeavesASheetWithStrayFlippedNormals) {
  // One flat sheet with a tenth of its normals flipped (on lines 7 spacings apart). A correct point
  // sees under a fifth of its ball facing the other way: no second sheet. A flipped point sees
  // under a fifth facing its way: no sheet of its own. Nothing moves.
  const int m = 61;
  PointCloud c;
  c.P.resize(m * m, 3);
  c.N.resize(m * m, 3);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      c.P.row(a * m + b) << a / 60.0, b / 60.0, 0.0;
      c.N.row(a * m + b) << 0, 0, (a + b) % 10 == 0 ? -1 : 1;
    }
  int moved = -1;
  const double W = 0.1;  // 6 spacings
  const Points Q = resolve_thin_features(c, W, &moved);
  EXPECT_EQ(moved, 0);
  EXPECT_EQ((Q - c.P).cwiseAbs().maxCoeff(), 0.0);
  PointCloud bare;
  bare.P = c.P;
  EXPECT_THROW(resolve_thin_features(bare, W), InvalidInputError);
  BaseSurfaceParams bad;
  bad.thin_width = -1;
  EXPECT_THROW(bad.validate(), InvalidInputError);
}

// At depth 6 (the sampling does not support 7) a hollow box whose wall is thinner than a cell
// (0.012 against cells of 1.1 / 64 = 0.017) comes out of screened Poisson with its two sheets joined
// or tunnelled; widened to 3 cells for the indicator function they come out as two closed spheres.
TEST(BaseSurface, ThinWidthSeparatesTheSheetsOfAThinWall) {
  const PointCloud c = hollow_box_cloud(0.012, 50000);
  const double d = average_spacing(c.P, 6);
  BaseSurfaceParams paper;
  paper.thin_width = 0;
  const BaseSurfaceResult off = base_surface(c, paper, d);
  EXPECT_EQ(off.depth, 6);
  EXPECT_EQ(off.thin_moved, 0);
  const MeshCheck a = check_mesh(off.mesh);
  EXPECT_FALSE(a.components == 2 && a.genus == 0) << "without it the sheets are not two spheres";
  const BaseSurfaceResult on = base_surface(c, BaseSurfaceParams{}, d);  // thin_width 3
  EXPECT_EQ(on.depth, 6);
  EXPECT_GT(on.thin_moved, c.P.rows() / 2);
  const MeshCheck b = check_mesh(on.mesh);
  EXPECT_EQ(b.components, 2);
  EXPECT_EQ(b.genus, 0) << "two spheres";
  EXPECT_TRUE(b.closed());
}

// The sheet fallback's cloud: two copies at +-offset along the normal, the second with the normal
// reversed; the same set of oriented points whatever the signs of the input normals.
TEST(SheetFallback, ThickenedSheetIsIndependentOfTheNormalSigns) {
  PointCloud c;
  c.P.resize(3, 3);
  c.N.resize(3, 3);
  c.P << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  c.N << 0, 0, 1, 0, 0, -1, 1, 0, 0;
  c.labels = {0, 2, 1};
  const PointCloud s = thickened_sheet(c, 0.25);
  ASSERT_EQ(s.P.rows(), 6);
  ASSERT_EQ(s.labels.size(), 6u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.P.row(i), c.P.row(i) + 0.25 * c.N.row(i));
    EXPECT_EQ(s.P.row(i + 3), c.P.row(i) - 0.25 * c.N.row(i));
    EXPECT_EQ(s.N.row(i), c.N.row(i));
    EXPECT_EQ(s.N.row(i + 3), -c.N.row(i));
    EXPECT_EQ(s.labels[static_cast<std::size_t>(i)], c.labels[static_cast<std::size_t>(i)]);
    EXPECT_EQ(s.labels[static_cast<std::size_t>(i + 3)], c.labels[static_cast<std::size_t>(i)]);
  }
  PointCloud flipped = c;
  flipped.N.row(1) *= -1;
  const PointCloud t = thickened_sheet(flipped, 0.25);
  // Row 1 and row 4 swap places; the oriented set is the same.
  EXPECT_EQ(t.P.row(1), s.P.row(4));
  EXPECT_EQ(t.N.row(1), s.N.row(4));
  EXPECT_EQ(t.P.row(4), s.P.row(1));
  EXPECT_EQ(t.N.row(4), s.N.row(1));
}

// Two triangles of areas 0.5 and 2; points at the vertices of the first only: the second's
// centroid is about 10 from every point, so exactly 2 / 2.5 of the area is bridged at a distance
// of 1, none at 20.
TEST(SheetFallback, BridgedAreaFractionOfTwoTriangles) {
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 10, 2, 0, 10, 0, 2, 10;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const Points near = m.V.topRows(3);
  const KdTree tree(near);
  EXPECT_DOUBLE_EQ(bridged_area_fraction(m, tree, 1.0), 0.8);
  EXPECT_DOUBLE_EQ(bridged_area_fraction(m, tree, 20.0), 0.0);
  const KdTree all(m.V);
  // With every vertex a point the centroids are 0.471 and 0.943 from the nearest one.
  EXPECT_DOUBLE_EQ(bridged_area_fraction(m, all, 0.4), 1.0);
  EXPECT_DOUBLE_EQ(bridged_area_fraction(m, all, 0.5), 0.8);
  EXPECT_DOUBLE_EQ(bridged_area_fraction(m, all, 1.0), 0.0);
  const KdTree empty(Points(0, 3));
  EXPECT_EQ(bridged_area_fraction(m, empty, 1.0), 0.0);
}

namespace {
/// An open box (the top face missing) sampled on its five faces with outward normals: what step 1
/// leaves of a thin-walled cup whose two sheets merged, or of a scan that saw no top.
PointCloud open_box(std::size_t n, double* delta) {
  const test::AnalyticShape b = test::box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5));
  const gt::SurfaceSamples s = gt::sample_surface(b.mesh, n, 11);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < s.P.rows(); ++i)
    if (s.P(i, 2) < 0.5 - 1e-9) keep.push_back(i);
  PointCloud c;
  c.P.resize(static_cast<Eigen::Index>(keep.size()), 3);
  c.N.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) {
    c.P.row(static_cast<Eigen::Index>(k)) = s.P.row(keep[k]);
    c.N.row(static_cast<Eigen::Index>(k)) = s.N.row(keep[k]);
  }
  *delta = average_spacing(c.P, 6);
  return c;
}
}  // namespace

// The oriented surface of the open box closes the top (1/6 of the area, far from every point).
// With a noise estimate that could have merged two sheets, the fallback's shell replaces it: closed,
// hugging the five faces (no bridged area, a volume of about 2 e times their area, every vertex
// e = kSheetOffset delta from the sheet). Without it (noise below half a spacing, unknown, or mode
// off) the closed box stays, as it should for a hole in the data.
TEST(SheetFallback, OpenSheetBecomesAShellOnlyWhenTheNoiseCouldHaveMergedTwoSheets) {
  double delta = 0;
  const PointCloud c = open_box(24000, &delta);
  ReconstructionParams p;
  p.sheet_fallback.noise_ratio = 0.3;
  const ReconstructionResult closed = reconstruct(c, p);
  EXPECT_FALSE(closed.sheet_fallback);
  EXPECT_EQ(closed.fallback_bridged_fraction, -1.0);
  EXPECT_GT(closed.bridged_fraction, 0.1);  // the lid: 1/6 of the area
  EXPECT_LT(closed.bridged_fraction, 0.2);
  EXPECT_NEAR(closed.check.volume, 1.0, 0.05);

  p.sheet_fallback.noise_ratio = 0.6;
  const ReconstructionResult shell = reconstruct(c, p);
  ASSERT_TRUE(shell.sheet_fallback);
  EXPECT_NEAR(shell.bridged_fraction, closed.bridged_fraction, 1e-12);
  EXPECT_GE(shell.fallback_bridged_fraction, 0.0);
  EXPECT_LT(shell.fallback_bridged_fraction, 0.01);
  EXPECT_TRUE(shell.valid);
  const double e = kSheetOffset * shell.delta;
  EXPECT_GT(shell.check.volume, 0.5 * 2 * e * 5.0);
  EXPECT_LT(shell.check.volume, 2.0 * 2 * e * 5.0);
  ASSERT_EQ(static_cast<Eigen::Index>(shell.vertex_index.size()), shell.mesh.V.rows());
  for (Eigen::Index v = 0; v < shell.mesh.V.rows(); ++v) {
    const Eigen::Index i = shell.vertex_index[static_cast<std::size_t>(v)];
    ASSERT_GE(i, 0);
    ASSERT_LT(i, c.P.rows());
    ASSERT_NEAR((shell.mesh.V.row(v) - c.P.row(i)).norm(), e, 1e-12);
  }

  p.sheet_fallback.mode = SheetFallbackParams::Mode::Off;
  EXPECT_FALSE(reconstruct(c, p).sheet_fallback);
  p.sheet_fallback.mode = SheetFallbackParams::Mode::Auto;
  p.sheet_fallback.noise_ratio = -1;  // unknown
  EXPECT_FALSE(reconstruct(c, p).sheet_fallback);
  p.sheet_fallback.noise_ratio = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(reconstruct(c, p), InvalidInputError);
}
