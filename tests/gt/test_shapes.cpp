#include "core/errors.h"
#include "gt/extrusion.h"
#include "gt/features.h"
#include "gt/mesh_checks.h"
#include "gt/shapes.h"
#include "gt_test_util.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rfeps::gt {
namespace {

using testing::EdgeSet;
constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> all_shape_names() {
  auto names = shape_names();
  for (const char* w : {"wedge45", "wedge77.5", "wedge135"}) names.push_back(w);
  return names;
}

class EveryShape : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryShape, IsAClosedOutwardOrientedManifoldOfTheRightGenus) {
  const ShapeModel m = make_shape(GetParam());
  EXPECT_EQ(m.name, GetParam());
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.inconsistent_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.unreferenced_vertices, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_GT(r.signed_volume, 0.0);
  EXPECT_EQ(r.euler, 2 - 2 * m.genus);
  EXPECT_EQ(r.genus(), m.genus);
  // Fits the unit cube [-0.5, 0.5]^3.
  EXPECT_LE(m.mesh.V.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  EXPECT_GE(m.mesh.V.cwiseAbs().maxCoeff(), 0.45);
}

TEST_P(EveryShape, FeatureCurvesRunAlongMeshEdgesAndEqualTheSharpEdges) {
  const ShapeModel m = make_shape(GetParam());
  EdgeSet curve;
  ASSERT_TRUE(testing::curve_edges(m.mesh, m.features, curve)) << "a curve leaves the mesh edges";
  // The sharp edges by construction are exactly the edges whose normals turn by more than 20
  // degrees: the smallest designed turn is 30 degrees (wedge150 apex), the largest turn between
  // tessellated faces of a curved surface is far below 20.
  const auto sharp = sharp_edges(m.mesh, 20.0);
  const EdgeSet sharp_set(sharp.begin(), sharp.end());
  EXPECT_EQ(curve, sharp_set);
  // Each edge is covered once.
  std::size_t segments = 0;
  for (const auto& c : m.features.curves) segments += static_cast<std::size_t>(c.rows() - 1);
  EXPECT_EQ(segments, curve.size());
  // Same curves (count, total length) from the dihedral angles of the mesh alone.
  const FeatureCurves d = dihedral_features(m.mesh, 20.0);
  EXPECT_EQ(d.size(), m.features.size());
  EXPECT_NEAR(d.total_length(), m.features.total_length(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Gt, EveryShape, ::testing::ValuesIn(all_shape_names()),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (auto& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(Shapes, NamesListedAreBuildable) {
  for (const auto& n : shape_names()) EXPECT_NO_THROW(make_shape(n)) << n;
  EXPECT_EQ(shape_names().size(), 10u);
}

TEST(Shapes, UnknownNamesAndBadParamsThrow) {
  EXPECT_THROW(make_shape("nope"), InvalidInputError);
  EXPECT_THROW(make_shape("wedge"), InvalidInputError);
  EXPECT_THROW(make_shape("wedgeX"), InvalidInputError);
  EXPECT_THROW(make_shape("wedge90deg"), InvalidInputError);
  EXPECT_THROW(make_shape("wedge10"), InvalidInputError);
  EXPECT_THROW(make_shape("wedge151"), InvalidInputError);
  EXPECT_THROW(make_wedge(29.99), InvalidInputError);
  EXPECT_THROW(make_wedge(std::nan("")), InvalidInputError);
  ShapeParams p;
  p.chord_tolerance = 0;
  EXPECT_THROW(make_shape("cube", p), InvalidInputError);
  p.chord_tolerance = 0.5;
  EXPECT_THROW(p.validate(), InvalidInputError);
  try {
    make_shape("nope");
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("block"), std::string::npos);  // lists the known names
  }
}

TEST(Shapes, CubeIsTheUnitCubeWithTwelveStraightFeatureCurves) {
  const ShapeModel m = make_shape("cube");
  EXPECT_EQ(m.mesh.F.rows(), 12);
  EXPECT_EQ(m.mesh.V.rows(), 8);
  EXPECT_DOUBLE_EQ(m.mesh.V.minCoeff(), -0.5);
  EXPECT_DOUBLE_EQ(m.mesh.V.maxCoeff(), 0.5);
  ASSERT_EQ(m.features.size(), 12u);
  EXPECT_NEAR(m.features.total_length(), 12.0, 1e-12);
  for (const auto& c : m.features.curves) {
    ASSERT_EQ(c.rows(), 2);
    EXPECT_NEAR((c.row(1) - c.row(0)).norm(), 1.0, 1e-12);
  }
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_NEAR(r.signed_volume, 1.0, 1e-12);
  EXPECT_NEAR(r.area, 6.0, 1e-12);
}

TEST(Shapes, SubdividedBoxKeepsTwelveStraightCurves) {
  const ShapeModel m = make_box(Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 0.5, 3), 4);
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(m.mesh.F.rows(), 6 * 4 * 4 * 2);
  EXPECT_NEAR(r.signed_volume, 2.0 * 0.5 * 1.0, 1e-12);
  ASSERT_EQ(m.features.size(), 12u);
  EXPECT_NEAR(m.features.total_length(), 4 * (2.0 + 0.5 + 1.0), 1e-12);
  for (const auto& c : m.features.curves) {
    ASSERT_EQ(c.rows(), 5);  // chained through the 3 grid vertices on the edge
    const Eigen::RowVector3d d = (c.row(4) - c.row(0)).normalized();
    for (int i = 1; i < 4; ++i)
      EXPECT_NEAR((c.row(i) - c.row(0)).cross(d).norm(), 0.0, 1e-12);  // straight
  }
  const FeatureCurves dh = dihedral_features(m.mesh);
  EXPECT_EQ(dh.size(), 12u);
  EXPECT_NEAR(dh.total_length(), m.features.total_length(), 1e-12);
  EXPECT_THROW(make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 1)), InvalidInputError);
  EXPECT_THROW(make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1), 0), InvalidInputError);
}

// Interior dihedral angle at the wedge's apex edge (x = 0, y = max), from the face normals.
double apex_dihedral_deg(const TriangleMesh& mesh) {
  const double ymax = mesh.V.col(1).maxCoeff();
  std::vector<Eigen::Vector3d> normals;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      auto on_apex = [&](int v) { return mesh.V(v, 0) == 0.0 && mesh.V(v, 1) == ymax; };
      if (on_apex(a) && on_apex(b)) {
        const Eigen::Vector3d A = mesh.V.row(mesh.F(f, 0)).transpose();
        const Eigen::Vector3d B = mesh.V.row(mesh.F(f, 1)).transpose();
        const Eigen::Vector3d C = mesh.V.row(mesh.F(f, 2)).transpose();
        normals.push_back((B - A).cross(C - A).normalized());
      }
    }
  if (normals.size() != 2) return -1;
  return 180.0 - std::acos(std::clamp(normals[0].dot(normals[1]), -1.0, 1.0)) * 180.0 / kPi;
}

TEST(Shapes, WedgeDihedralAngleIsWhatWasAsked) {
  for (double d : {30.0, 45.0, 60.0, 77.5, 90.0, 120.0, 135.0, 150.0}) {
    const ShapeModel m = make_wedge(d);
    EXPECT_NEAR(apex_dihedral_deg(m.mesh), d, 1e-9) << d;
    // Cross-section's larger extent is 1; prism length 1.
    const Eigen::RowVector3d ext = m.mesh.V.colwise().maxCoeff() - m.mesh.V.colwise().minCoeff();
    EXPECT_NEAR(std::max(ext[0], ext[1]), 1.0, 1e-12) << d;
    EXPECT_NEAR(ext[2], 1.0, 1e-12);
    // 3 prism edges + 2 x 3 cap edges.
    EXPECT_EQ(m.features.size(), 9u) << d;
  }
  // Through make_shape too.
  EXPECT_NEAR(apex_dihedral_deg(make_shape("wedge60").mesh), 60.0, 1e-9);
  // dihedral_features sees the apex exactly when the normals turn by more than the threshold.
  const ShapeModel w120 = make_wedge(120);  // normals turn by 60 degrees at the apex
  EXPECT_EQ(dihedral_features(w120.mesh, 59.0).size(), 9u);
  // Without the apex edge (length 1) the two cap edges at the apex chain into one curve.
  const FeatureCurves above = dihedral_features(w120.mesh, 61.0);
  EXPECT_EQ(above.size(), 6u);
  EXPECT_NEAR(above.total_length(), w120.features.total_length() - 1.0, 1e-12);
}

TEST(Shapes, CylinderHasTwoCircularFeatureCurvesAndSmallChordError) {
  const ShapeParams p;
  const ShapeModel m = make_shape("cylinder", p);
  ASSERT_EQ(m.features.size(), 2u);
  const int n = circle_segments(0.5, p.chord_tolerance);
  for (const auto& c : m.features.curves) {
    EXPECT_EQ(c.rows(), n + 1);
    EXPECT_EQ(c.row(0), c.row(c.rows() - 1));  // closed curves repeat their first point
    for (Eigen::Index i = 0; i < c.rows(); ++i) {
      EXPECT_NEAR(std::hypot(c(i, 0), c(i, 1)), 0.5, 1e-15);
      EXPECT_NEAR(std::abs(c(i, 2)), 0.5, 0.0);
    }
  }
  EXPECT_NEAR(m.features.total_length(), 2 * 2 * n * 0.5 * std::sin(kPi / n), 1e-12);
  EXPECT_NEAR(m.features.total_length(), 2 * kPi, 1e-3);
  // Chord error of the side: r (1 - cos(pi / n)) below the tolerance.
  EXPECT_LE(0.5 * (1 - std::cos(kPi / n)), p.chord_tolerance);
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_NEAR(r.signed_volume, kPi * 0.25, kPi * 0.25 * 2 * 2 * p.chord_tolerance / 0.5);
}

TEST(Shapes, CircleSegmentsMeetTheChordTolerance) {
  for (double r : {0.05, 0.1, 0.5, 2.0})
    for (double tol : {1e-3, 5e-5, 1e-6}) {
      const int n = circle_segments(r, tol);
      EXPECT_EQ(n % 4, 0);
      EXPECT_GE(n, 8);
      EXPECT_LE(r * (1 - std::cos(kPi / n)), tol * (1 + 1e-12));
      if (n > 8) {  // and is the smallest such
        EXPECT_GT(r * (1 - std::cos(kPi / (n - 4))), tol);
      }
    }
  EXPECT_THROW(circle_segments(0, 1e-3), InvalidInputError);
}

TEST(Shapes, SphereIsWithinTheChordToleranceAndHasNoFeatures) {
  const ShapeParams p;
  const ShapeModel m = make_shape("sphere", p);
  EXPECT_EQ(m.features.size(), 0u);
  EXPECT_TRUE(dihedral_features(m.mesh).curves.empty());
  for (Eigen::Index i = 0; i < m.mesh.V.rows(); ++i) EXPECT_NEAR(m.mesh.V.row(i).norm(), 0.5, 1e-15);
  double dev = 0;
  for (Eigen::Index f = 0; f < m.mesh.F.rows(); ++f) {
    const Eigen::Vector3d A = m.mesh.V.row(m.mesh.F(f, 0)).transpose();
    const Eigen::Vector3d B = m.mesh.V.row(m.mesh.F(f, 1)).transpose();
    const Eigen::Vector3d C = m.mesh.V.row(m.mesh.F(f, 2)).transpose();
    dev = std::max(dev, 0.5 - ((A + B + C) / 3).norm());  // centroid: the deepest point
  }
  EXPECT_LE(dev, p.chord_tolerance);
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_NEAR(r.area, kPi, kPi * 4 * p.chord_tolerance / 0.5);
  // Coarser tolerance, coarser sphere; still within it.
  const ShapeModel coarse = make_sphere(2.0, 1e-2);
  EXPECT_LT(coarse.mesh.F.rows(), m.mesh.F.rows());
  EXPECT_TRUE(check_mesh(coarse.mesh).closed_manifold());
  EXPECT_THROW(make_sphere(0.0, 1e-3), InvalidInputError);
  EXPECT_THROW(make_sphere(1.0, 1e-7), InvalidInputError);
}

TEST(Shapes, BlockHasTheDesignedVolumeAndFeatures) {
  const ShapeParams p;
  const ShapeModel m = make_shape("block", p);
  // Polygon areas of the tessellated circles.
  auto ngon = [&](double r) {
    const int n = circle_segments(r, p.chord_tolerance);
    return 0.5 * n * r * r * std::sin(2 * kPi / n);
  };
  const double hole = ngon(0.1), pocket = ngon(0.05);
  const double slot = (0.5 - 0.33) * 0.14 + 0.5 * ngon(0.07);
  const double v0 = (1.0 * 0.6 - slot - hole) * 0.2;
  const double v1 = (0.65 * 0.6 - hole) * 0.15;
  const double v2 = (0.18 * 0.6 - pocket + 0.35 * 0.6 - hole) * 0.15;
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_NEAR(r.signed_volume, v0 + v1 + v2, 1e-12);
  EXPECT_EQ(r.genus(), 1);
  // Closed circular curves: hole top and bottom, pocket rim and floor.
  int closed = 0;
  for (const auto& c : m.features.curves)
    if (c.rows() > 2 && c.row(0) == c.row(c.rows() - 1)) ++closed;
  EXPECT_EQ(closed, 4);
  // Many straight and curved sharp edges.
  EXPECT_GE(m.features.size(), 40u);
}

TEST(Shapes, LBracketHasTwoMountingHoles) {
  const ShapeModel m = make_shape("lbracket");
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_EQ(r.genus(), 2);
  int closed = 0;
  for (const auto& c : m.features.curves)
    if (c.rows() > 2 && c.row(0) == c.row(c.rows() - 1)) ++closed;
  EXPECT_EQ(closed, 4);
}

TEST(Extrusion, OverhangGivesDownwardFacesAndAClosedManifold) {
  // A mushroom: a thin stem under a wide cap.
  std::vector<ExtrusionLayer> layers(2);
  layers[0] = {0, 1, {polygon_loop({{0.4, 0.4}, {0.6, 0.4}, {0.6, 0.6}, {0.4, 0.6}})}};
  layers[1] = {1, 1.5, {polygon_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}})}};
  const ShapeModel m = extrude_layers("mushroom", layers, 0);
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_EQ(r.euler, 2);
  EXPECT_NEAR(r.signed_volume, 0.04 + 0.5, 1e-12);
  EXPECT_NEAR(m.features.total_length(), 2 * 0.8 + 4 * 1 + 8 * 1 + 4 * 0.5, 1e-12);
  // Clockwise input loops are reoriented.
  layers[1].loops[0] = polygon_loop({{0, 0}, {0, 1}, {1, 1}, {1, 0}});
  EXPECT_NEAR(check_mesh(extrude_layers("m2", layers, 0).mesh).signed_volume, 0.54, 1e-12);
}

TEST(Extrusion, SharedWallsAreMatchedWithoutTJunctions) {
  // A step: the upper layer shares three sides with the lower one, partly.
  std::vector<ExtrusionLayer> layers(2);
  layers[0] = {0, 1, {polygon_loop({{0, 0}, {2, 0}, {2, 1}, {0, 1}})}};
  layers[1] = {1, 2, {polygon_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}})}};
  const ShapeModel m = extrude_layers("step", layers, 0);
  const MeshReport r = check_mesh(m.mesh);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_EQ(r.euler, 2);
  EXPECT_NEAR(r.signed_volume, 3.0, 1e-12);
  // An L-shaped solid in side view: 8 + 8 + 2 vertical... check by dihedral angles instead.
  EXPECT_EQ(dihedral_features(m.mesh).size(), m.features.size());
  EXPECT_NEAR(dihedral_features(m.mesh).total_length(), m.features.total_length(), 1e-12);
}

TEST(Extrusion, BadStacksThrow) {
  const auto sq = polygon_loop({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_THROW(extrude_layers("e", {}, 0), InvalidInputError);
  EXPECT_THROW(extrude_layers("e", {{0, 0, {sq}}}, 0), InvalidInputError);          // z_lo == z_hi
  EXPECT_THROW(extrude_layers("e", {{0, 1, {}}}, 0), InvalidInputError);            // no loops
  EXPECT_THROW(extrude_layers("e", {{0, 1, {sq}}, {1.5, 2, {sq}}}, 0), InvalidInputError);  // gap
  EXPECT_THROW(extrude_layers("e", {{0, 1, {polygon_loop({{0, 0}, {1, 0}})}}}, 0), InvalidInputError);
  EXPECT_THROW(extrude_layers("e", {{0, 1, {polygon_loop({{0, 0}, {1, 0}, {2, 0}})}}}, 0),
               InvalidInputError);  // zero area
  EXPECT_THROW(extrude_layers("e", {{0, 1, {polygon_loop({{0, 0}, {1, 0}, {1, 0}, {0, 1}})}}}, 0),
               InvalidInputError);  // repeated point
  ProfileLoop bad = sq;
  bad.corner.pop_back();
  EXPECT_THROW(extrude_layers("e", {{0, 1, {bad}}}, 0), InvalidInputError);
  bad = sq;
  bad.points[1].x() = std::nan("");
  EXPECT_THROW(extrude_layers("e", {{0, 1, {bad}}}, 0), InvalidInputError);
  // Crossing loops in one layer.
  const auto sq2 = polygon_loop({{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}});
  EXPECT_THROW(extrude_layers("e", {{0, 1, {sq, sq2}}}, 0), InvalidInputError);
  // Side by side layers sharing an edge with opposite orientations: non-manifold.
  const auto right = polygon_loop({{1, 0}, {2, 0}, {2, 1}, {1, 1}});
  EXPECT_THROW(extrude_layers("e", {{0, 1, {sq}}, {1, 2, {right}}}, 0), InvalidInputError);
  EXPECT_THROW(circle_loop({0, 0}, 0, 8), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::gt
