#include "core/errors.h"
#include "gt/features.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rfeps::gt {
namespace {

namespace fs = std::filesystem;

TEST(ChainEdges, OpenChainsJunctionsAndLoops) {
  Points V(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << i, 0, 0;
  // A path 0-1-2, a junction at 3 with 3-4, 3-5, 3-6, and a triangle loop 7-? none: use 0..2 path
  std::vector<std::array<int, 2>> E = {{1, 0}, {2, 1}, {3, 4}, {5, 3}, {3, 6}, {6, 3}, {4, 4}};
  FeatureCurves c = chain_edges(V, E);
  ASSERT_EQ(c.size(), 4u);  // 0-1-2, 3-4, 3-5, 3-6 (duplicate 3-6 and self-edge 4-4 ignored)
  EXPECT_EQ(c.curves[0].rows(), 3);
  EXPECT_EQ(c.curves[0](0, 0), 0);
  EXPECT_EQ(c.curves[0](2, 0), 2);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(c.curves[static_cast<std::size_t>(i)].rows(), 2);
  // A closed loop repeats its first point.
  FeatureCurves loop = chain_edges(V, {{5, 6}, {6, 7}, {7, 5}});
  ASSERT_EQ(loop.size(), 1u);
  ASSERT_EQ(loop.curves[0].rows(), 4);
  EXPECT_EQ(loop.curves[0].row(0), loop.curves[0].row(3));
  EXPECT_EQ(loop.curves[0](0, 0), 5);
  EXPECT_THROW(chain_edges(V, {{0, 8}}), InvalidInputError);
  EXPECT_THROW(chain_edges(V, {{-1, 2}}), InvalidInputError);
  EXPECT_TRUE(chain_edges(V, {}).curves.empty());
}

TEST(DihedralFeatures, CubeHasTwelveStraightCurvesOfTotalLengthTwelve) {
  const ShapeModel cube = make_shape("cube");
  const FeatureCurves c = dihedral_features(cube.mesh);
  ASSERT_EQ(c.size(), 12u);
  EXPECT_NEAR(c.total_length(), 12.0, 1e-12);
  for (const auto& k : c.curves) {
    ASSERT_EQ(k.rows(), 2);
    // Along one axis: exactly two coordinates agree.
    int same = 0;
    for (int d = 0; d < 3; ++d) same += k(0, d) == k(1, d);
    EXPECT_EQ(same, 2);
  }
  // The face diagonals (flat) are not features at any threshold up to 89 degrees, the edges
  // (90 degrees) are not features at 90.
  EXPECT_EQ(dihedral_features(cube.mesh, 0.0).size(), 12u);
  EXPECT_EQ(dihedral_features(cube.mesh, 89.0).size(), 12u);
  EXPECT_EQ(dihedral_features(cube.mesh, 90.5).size(), 0u);
}

TEST(DihedralFeatures, InconsistentOrientationBoundaryAndBadThreshold) {
  ShapeModel cube = make_shape("cube");
  TriangleMesh flipped = cube.mesh;
  for (Eigen::Index f = 0; f < flipped.F.rows(); f += 3) std::swap(flipped.F(f, 1), flipped.F(f, 2));
  const FeatureCurves c = dihedral_features(flipped);
  EXPECT_EQ(c.size(), 12u);
  EXPECT_NEAR(c.total_length(), 12.0, 1e-12);
  // Drop two faces (one square side): its 4 edges become boundary edges, not features; the other
  // 8 cube edges remain (chained at the 4 corners of the hole into longer or equal curves).
  TriangleMesh open = cube.mesh;
  open.F.conservativeResize(10, 3);
  EXPECT_NEAR(dihedral_features(open).total_length(), 8.0, 1e-12);
  EXPECT_THROW(dihedral_features(cube.mesh, -1), InvalidInputError);
  EXPECT_THROW(dihedral_features(cube.mesh, 180), InvalidInputError);
  EXPECT_THROW(dihedral_features(cube.mesh, std::nan("")), InvalidInputError);
  TriangleMesh bad = cube.mesh;
  bad.F(0, 0) = 100;
  EXPECT_THROW(dihedral_features(bad), InvalidInputError);
}

class AbcYaml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rfeps_gt_abc_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    mesh_.V.resize(6, 3);
    for (int i = 0; i < 6; ++i) mesh_.V.row(i) << i, 10 * i, 100 * i;
    mesh_.F.resize(2, 3);
    mesh_.F << 0, 1, 2, 3, 4, 5;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // The message of the InvalidInputError thrown by reading `text`.
  std::string error_of(const std::string& text) {
    const std::string p = write("bad.yml", text);
    try {
      read_abc_features(p, mesh_);
    } catch (const InvalidInputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p), std::string::npos) << "message does not name the file: " << msg;
      return msg;
    }
    ADD_FAILURE() << "no InvalidInputError for:\n" << text;
    return "";
  }
  fs::path dir_;
  TriangleMesh mesh_;
};

TEST_F(AbcYaml, ReadsSharpCurvesInBlockAndFlowStyle) {
  const std::string p = write("f.yml", R"(curves:
- sharp: true
  type: Line
  vert_indices:
  - 0
  - 1
  - 2
  vert_parameters:
  - 0.0
  - 0.5
  - 1.0
- sharp: false
  type: BSpline
  vert_indices: [3, 4]
- location: [0.0, 0.0, 0.0]   # extra keys are ignored
  radius: 1.5
  sharp: true
  type: Circle
  vert_indices: [5, 4, 3, 5]
  vert_parameters: [0.0, 1.0, 2.0, 6.28]
- sharp: true
  type: Line
  vert_indices: [2]
surfaces:
- type: Plane
  face_indices: [0, 1]
  location: [0, 0, 0]
)");
  const FeatureCurves c = read_abc_features(p, mesh_);
  ASSERT_EQ(c.size(), 2u);  // the non-sharp curve and the single-vertex curve are skipped
  ASSERT_EQ(c.curves[0].rows(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(c.curves[0].row(i), mesh_.V.row(i));
  ASSERT_EQ(c.curves[1].rows(), 4);
  EXPECT_EQ(c.curves[1].row(0), mesh_.V.row(5));
  EXPECT_EQ(c.curves[1].row(1), mesh_.V.row(4));
  EXPECT_EQ(c.curves[1].row(3), mesh_.V.row(5));
}

TEST_F(AbcYaml, SectionOrderFlowStyleAndLineNumbersAfterSkippedSections) {
  // `surfaces` first (its content is skipped, its lines still count).
  const std::string text = "surfaces:\n- type: Plane\n  face_indices:\n  - 0\n  - 1\n"
                           "curves:\n- sharp: true\n  vert_indices: [1, 2]\n";
  FeatureCurves c = read_abc_features(write("s.yml", text), mesh_);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.curves[0].row(1), mesh_.V.row(2));
  const std::string m = error_of("surfaces:\n- type: Plane\n  face_indices: [0, 1]\n"
                                 "curves:\n- sharp: true\n  vert_indices:\n  - 1\n  - 99\n");
  EXPECT_NE(m.find("bad.yml:8:"), std::string::npos) << m;
  // A flow-style document is parsed as a whole.
  c = read_abc_features(write("f.yml", "{curves: [{sharp: true, vert_indices: [3, 4, 5]}], "
                                       "surfaces: [{type: Plane}]}\n"),
                        mesh_);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.curves[0].rows(), 3);
  // Indentless and indented sequences, comments, CRLF line ends.
  c = read_abc_features(write("i.yml", "# header\r\ncurves:\r\n  - sharp: true # yes\r\n"
                                       "    vert_indices:\r\n      - 0\r\n      - 5\r\n"),
                        mesh_);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.curves[0].row(1), mesh_.V.row(5));
}

TEST_F(AbcYaml, EmptyCurveLists) {
  EXPECT_TRUE(read_abc_features(write("a.yml", "curves: []\nsurfaces: []\n"), mesh_).curves.empty());
  EXPECT_TRUE(read_abc_features(write("b.yml", "curves:\nsurfaces:\n"), mesh_).curves.empty());
}

TEST_F(AbcYaml, ErrorsNameTheFileLineAndProblem) {
  EXPECT_THROW(read_abc_features((dir_ / "missing.yml").string(), mesh_), IoError);
  std::string m = error_of("curves:\n- sharp: true\n  vert_indices: [0, 1\n");
  EXPECT_NE(m.find("invalid YAML"), std::string::npos) << m;
  m = error_of("surfaces: []\n");
  EXPECT_NE(m.find("no 'curves' key"), std::string::npos) << m;
  m = error_of("curves: 5\n");
  EXPECT_NE(m.find("must be a sequence"), std::string::npos) << m;
  m = error_of("- 1\n- 2\n");
  EXPECT_NE(m.find("mapping"), std::string::npos) << m;
  m = error_of("curves:\n- 7\n");
  EXPECT_NE(m.find("curves[0] is not a mapping"), std::string::npos) << m;
  m = error_of("curves:\n- type: Line\n  vert_indices: [0, 1]\n");
  EXPECT_NE(m.find("no 'sharp' key"), std::string::npos) << m;
  m = error_of("curves:\n- sharp: maybe\n  vert_indices: [0, 1]\n");
  EXPECT_NE(m.find("sharp must be true or false"), std::string::npos) << m;
  EXPECT_NE(m.find(":2"), std::string::npos) << m;  // line 2
  m = error_of("curves:\n- sharp: true\n  type: Line\n");
  EXPECT_NE(m.find("no 'vert_indices' key"), std::string::npos) << m;
  m = error_of("curves:\n- sharp: true\n  vert_indices: 3\n");
  EXPECT_NE(m.find("vert_indices must be a sequence"), std::string::npos) << m;
  m = error_of("curves:\n- sharp: true\n  vert_indices: [0, 1.5]\n");
  EXPECT_NE(m.find("vert_indices[1] is not an integer"), std::string::npos) << m;
  m = error_of("curves:\n- sharp: true\n  vert_indices: [0, 1]\n- sharp: false\n  vert_indices:\n  - 0\n  - 6\n");
  EXPECT_NE(m.find("curves[1].vert_indices[1] = 6 is out of range"), std::string::npos) << m;
  EXPECT_NE(m.find(":7"), std::string::npos) << m;  // line 7
  m = error_of("curves:\n- sharp: true\n  vert_indices: [-1, 0]\n");
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
}

TEST(AbcFeatureCandidates, SameStemAndAbcNaming) {
  const auto c = abc_feature_candidates("/d/x/00000006_d4fe_trimesh_001.obj");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], "/d/x/00000006_d4fe_trimesh_001.yml");
  EXPECT_EQ(c[1], "/d/x/00000006_d4fe_trimesh_001.yaml");
  EXPECT_EQ(c[2], "/d/x/00000006_d4fe_features_001.yml");
  const auto d = abc_feature_candidates("fandisk.off");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "fandisk.yml");
}

}  // namespace
}  // namespace rfeps::gt
