#include "tests/core/io_test_fixture.h"

namespace rfeps {
namespace {

using namespace test_io;

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(IoTest, PlyCloudRoundTripExactBothEncodings) {
  for (PlyEncoding enc : {PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii})
    for (bool normals : {false, true})
      for (bool labels : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "ascii=" << (enc == PlyEncoding::Ascii) << " normals=" << normals
                                          << " labels=" << labels);
        const PointCloud c = random_cloud(500, normals, labels);
        const std::string f = path("c.ply");
        write_point_cloud(f, c, enc);
        // ASCII uses the shortest exact decimal form, so both encodings are exact.
        expect_same_cloud(read_point_cloud(f), c);
      }
}

TEST_F(IoTest, XyzRoundTrips) {
  const PointCloud c = random_cloud(300, true, true);
  write_point_cloud(path("a.xyzn"), c);
  write_point_cloud(path("a.pwn"), c);
  write_point_cloud(path("a.xyz"), c);  // positions only: normals and labels are dropped
  PointCloud pn = c;
  pn.labels.clear();
  expect_same_cloud(read_point_cloud(path("a.xyzn")), pn);
  expect_same_cloud(read_point_cloud(path("a.pwn")), pn);
  PointCloud p = pn;
  p.N.resize(0, 3);
  expect_same_cloud(read_point_cloud(path("a.xyz")), p);
  // Upper-case extension works too.
  write_point_cloud(path("B.XYZ"), p);
  expect_same_cloud(read_point_cloud(path("B.XYZ")), p);
}

TEST_F(IoTest, MeshRoundTripsExact) {
  const TriangleMesh m = random_mesh(3);
  for (const std::string ext : {"ply", "off", "obj"})
    for (PlyEncoding enc : {PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii}) {
      SCOPED_TRACE(ext);
      const std::string f = path("m." + ext);
      write_mesh(f, m, enc);
      expect_same_mesh(read_mesh(f), m);  // ASCII written with 17 significant digits
    }
}

TEST_F(IoTest, StlRoundTripBothEncodingsMergesVertices) {
  const TriangleMesh m = octahedron();
  for (PlyEncoding enc : {PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii}) {
    const std::string f = path("m.stl");
    write_mesh(f, m, enc);
    const TriangleMesh r = read_mesh(f);
    EXPECT_EQ(r.V.rows(), 6);  // 24 corners merged into 6 vertices
    expect_same_geometry(m, r);
    if (enc == PlyEncoding::BinaryLittleEndian) {
      EXPECT_EQ(fs::file_size(f), 84u + 50u * 8u);
    }
  }
  // ASCII STL keeps full double precision; binary rounds to float.
  const TriangleMesh d = random_mesh(5);
  write_mesh(path("d.stl"), d, PlyEncoding::Ascii);
  expect_same_geometry(d, read_mesh(path("d.stl")));
  write_mesh(path("e.stl"), d, PlyEncoding::BinaryLittleEndian);
  const TriangleMesh e = read_mesh(path("e.stl"));
  ASSERT_EQ(e.F.rows(), d.F.rows());
  for (int f = 0; f < d.F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(e.V(e.F(f, c), k), static_cast<double>(static_cast<float>(d.V(d.F(f, c), k))));
}

TEST_F(IoTest, FeatureCurvesRoundTrip) {
  FeatureCurves fc;
  Points open(3, 3);
  open << 0, 0, 0, 1.1, 0, 0, 1.1, 2.2, 1.0 / 3;
  Points closed(5, 3);
  closed << 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0, 0, 1;
  fc.curves = {open, closed};
  write_feature_curves(path("f.obj"), fc);
  const FeatureCurves r = read_feature_curves(path("f.obj"));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_TRUE(r.curves[0] == open);
  EXPECT_TRUE(r.curves[1] == closed);
  EXPECT_DOUBLE_EQ(r.total_length(), fc.total_length());
  // No curves at all is a valid (non-empty) file.
  write_feature_curves(path("none.obj"), FeatureCurves{});
  EXPECT_EQ(read_feature_curves(path("none.obj")).size(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Hand-crafted files (tests against the formats, not only against our writers)

TEST_F(IoTest, HandwrittenAsciiPlyCloudSkipsOtherProperties) {
  const std::string f = write_raw("h.ply",
                                  "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\n"
                                  "element vertex 2\r\n"
                                  "property float x\r\nproperty float y\r\nproperty float z\r\n"
                                  "property uchar red\r\nproperty list uchar int junk\r\n"
                                  "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
                                  "property uchar label\r\n"
                                  "element camera 1\r\nproperty double f\r\n"
                                  "end_header\r\n"
                                  "1 2 3 255 2 7 8 0 0 1 2\r\n"
                                  "-1.5 +2.5e1 -3e-1 0 0 0 1 0 1\r\n"
                                  "35.0\r\n");
  const PointCloud c = read_point_cloud(f);
  ASSERT_EQ(c.size(), 2);
  EXPECT_EQ(c.P(0, 0), 1);
  EXPECT_EQ(c.P(0, 2), 3);
  EXPECT_EQ(c.P(1, 1), 25);
  EXPECT_EQ(c.P(1, 2), -0.3);
  EXPECT_EQ(c.N(0, 2), 1);
  EXPECT_EQ(c.N(1, 1), 1);
  EXPECT_EQ(c.labels, (std::vector<std::uint8_t>{2, 1}));
}

TEST_F(IoTest, HandwrittenBinaryPlyCloudLittleAndBigEndian) {
  for (bool big : {false, true}) {
    std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "property int extra\n" + (big ? "property list uchar float junk\n" : "") +
                    "property uchar label\nelement edge 1\n"
                    "property list uchar int vertex_indices\nend_header\n";
    const float xyz[3][3] = {{0.5f, 1, 2}, {-3, 4.25f, 5}, {6, 7, -8.125f}};
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) big ? put_be(s, xyz[i][k]) : put(s, xyz[i][k]);
      big ? put_be(s, std::int32_t(-99)) : put(s, std::int32_t(-99));
      if (big) {  // a variable-length vertex property (i floats) that must be skipped
        s.push_back(static_cast<char>(i));
        for (int j = 0; j < i; ++j) put_be(s, 1e30f);
      }
      s.push_back(static_cast<char>(i));
    }
    s.push_back(2);
    for (std::int32_t v : {0, 1}) big ? put_be(s, v) : put(s, v);
    const PointCloud c = read_point_cloud(write_raw(big ? "be.ply" : "le.ply", s));
    ASSERT_EQ(c.size(), 3);
    EXPECT_FALSE(c.has_normals());
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(c.P(i, k), xyz[i][k]);
    EXPECT_EQ(c.labels, (std::vector<std::uint8_t>{0, 1, 2}));
  }
}

TEST_F(IoTest, HandwrittenPlyMeshesFanTriangulate) {
  // ASCII, quad + triangle, `vertex_index` spelling, a face property after the list.
  const std::string a = write_raw("a.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\n"
                                  "property double y\nproperty double z\nelement face 2\n"
                                  "property list uchar uint vertex_index\nproperty uchar flags\nend_header\n"
                                  "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
                                  "4 0 1 2 3 9\n3 0 1 4 9\n");
  const TriangleMesh m = read_mesh(a);
  EXPECT_EQ(m.V.rows(), 5);
  ASSERT_EQ(m.F.rows(), 3);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 1, 4));
  // Binary big-endian with float coordinates and an int list count.
  std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.25f}) put_be(s, v);
  for (std::int32_t v : {4, 3, 2, 1, 0}) put_be(s, v);
  const TriangleMesh b = read_mesh(write_raw("b.ply", s));
  EXPECT_EQ(b.V(3, 2), 0.25);
  ASSERT_EQ(b.F.rows(), 2);
  EXPECT_EQ(b.F.row(0), Eigen::RowVector3i(3, 2, 1));
  EXPECT_EQ(b.F.row(1), Eigen::RowVector3i(3, 1, 0));
}

TEST_F(IoTest, HandwrittenOff) {
  const std::string f = write_raw("h.off",
                                  "# a comment line\nCOFF\n# counts next\n5 2 0\n"
                                  "0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n1 1 0 0 0 0 255\n"
                                  "0 1 0  0 0 0 255 # trailing comment\n\n0.5 0.5 1 0 0 0 255\n"
                                  "4 0 1 2 3 255 0 0\n3 0 1 4\n");
  const TriangleMesh m = read_mesh(f);
  EXPECT_EQ(m.V.rows(), 5);
  EXPECT_EQ(m.V(4, 2), 1);
  ASSERT_EQ(m.F.rows(), 3);
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 1, 4));
  // Counts on the keyword line.
  const TriangleMesh t = read_mesh(write_raw("t.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(t.F.rows(), 1);
}

TEST_F(IoTest, HandwrittenObj) {
  const std::string f = write_raw("h.obj",
                                  "# by hand\nmtllib x.mtl\no thing\n"
                                  "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 0 0.5 0.5 0.5\n"
                                  "vt 0 0\nvn 0 0 1\ng group\ns off\nusemtl m\n"
                                  "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
                                  "v 0.5 0.5 1\n"
                                  "f -5//1 -4//1 -1//1\n"
                                  "f 2/1 3/1 5/1\n"
                                  "l 1 2\n");
  const TriangleMesh m = read_mesh(f);
  EXPECT_EQ(m.V.rows(), 5);
  ASSERT_EQ(m.F.rows(), 4);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(m.F.row(3), Eigen::RowVector3i(1, 2, 4));
}

TEST_F(IoTest, HandwrittenAsciiStl) {
  const std::string f = write_raw("h.stl",
                                  "solid square\n"
                                  "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
                                  "      vertex 1 1 0\n    endloop\n  endfacet\n"
                                  "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 1 0\n"
                                  "      vertex -0 1 0\n    endloop\n  endfacet\n"
                                  "endsolid square\n");
  const TriangleMesh m = read_mesh(f);
  EXPECT_EQ(m.V.rows(), 4);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
}

TEST_F(IoTest, HandwrittenBinaryStlStartingWithSolid) {
  std::string s = "solid but actually binary";
  s.resize(80, ' ');
  put(s, std::uint32_t(2));
  const float tris[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, -0.f, 1, 0}};
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put(s, 0.f);  // normal
    for (float v : t) put(s, v);
    put(s, std::uint16_t(0));
  }
  const TriangleMesh m = read_mesh(write_raw("b.stl", s));
  EXPECT_EQ(m.V.rows(), 4);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.V(3, 1), 1);
}

TEST_F(IoTest, HandwrittenXyzAndPwn) {
  const PointCloud a = read_point_cloud(write_raw("a.xyz", "# pts\n1 2 3\n\n+4.5 -5e-1 6\r\n7\t8 9\n"));
  ASSERT_EQ(a.size(), 3);
  EXPECT_FALSE(a.has_normals());
  EXPECT_EQ(a.P(1, 0), 4.5);
  EXPECT_EQ(a.P(1, 1), -0.5);
  EXPECT_EQ(a.P(2, 2), 9);
  const PointCloud b = read_point_cloud(write_raw("b.pwn", "2\n0 0 0 0 0 1\n1 1 1 0 1 0\n"));
  ASSERT_EQ(b.size(), 2);
  EXPECT_EQ(b.N(1, 1), 1);
  // .xyz with 6 columns: normals are read too.
  EXPECT_TRUE(read_point_cloud(write_raw("c.xyz", "0 0 0 0 0 1\n")).has_normals());
}

TEST_F(IoTest, HandwrittenFeatureCurves) {
  const FeatureCurves fc = read_feature_curves(
      write_raw("f.obj", "# curves\nv 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3 1\nv 5 5 5\nl -2 -1\n"));
  ASSERT_EQ(fc.size(), 2u);
  EXPECT_EQ(fc.curves[0].rows(), 4);
  EXPECT_TRUE(fc.curves[0].row(3) == fc.curves[0].row(0));
  EXPECT_EQ(fc.curves[1](0, 1), 1);
  EXPECT_EQ(fc.curves[1](1, 2), 5);
}

// A 100K-point binary PLY with normals and labels round-trips exactly (its read and write speed is
// measured by bench/core/bench_io.cpp, not asserted here).
TEST_F(IoTest, BinaryPly100kRoundTrips) {
  const PointCloud c = random_cloud(100000, true, true, 7);
  const std::string f = path("big.ply");
  write_point_cloud(f, c);
  const PointCloud r = read_point_cloud(f);
  ASSERT_EQ(r.size(), 100000);
  expect_same_cloud(r, c);
}

}  // namespace
}  // namespace rfeps
