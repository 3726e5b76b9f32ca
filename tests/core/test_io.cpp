#include "core/errors.h"
#include "core/io.h"
#include "core/stopwatch.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

namespace rfeps {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("rfeps_test_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write_raw(const std::string& name, const std::string& bytes) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::size_t file_count() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
};

/// Runs `f`, expects exception type E whose message contains `file` and `needle`.
template <typename E>
void expect_error(const std::function<void()>& f, const std::string& file, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const E& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << "message does not name the file: " << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << "message lacks '" << needle << "': " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

PointCloud random_cloud(int n, bool normals, bool labels, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10, 10);
  PointCloud c;
  c.P.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) c.P(i, k) = u(rng);
  if (normals) {
    c.N.resize(n, 3);
    for (int i = 0; i < n; ++i) {
      Eigen::RowVector3d v(u(rng), u(rng), u(rng));
      c.N.row(i) = v.normalized();
    }
  }
  if (labels)
    for (int i = 0; i < n; ++i) c.labels.push_back(static_cast<std::uint8_t>(rng() % 3));
  return c;
}

/// Octahedron with coordinates exactly representable as float (so binary STL round-trips exactly).
TriangleMesh octahedron() {
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 1.5, 0, 0, -1.5, 0, 0, 0, 2.25, 0, 0, -2.25, 0, 0, 0, 0.125, 0, 0, -0.125;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  return m;
}

/// A mesh with arbitrary doubles (not float-representable).
TriangleMesh random_mesh(unsigned seed) {
  TriangleMesh m = octahedron();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) m.V(i, k) += u(rng) * M_PI;
  return m;
}

void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.P.rows(), b.P.rows());
  EXPECT_TRUE(a.P == b.P);
  ASSERT_EQ(a.N.rows(), b.N.rows());
  EXPECT_TRUE(a.N == b.N);
  EXPECT_EQ(a.labels, b.labels);
}

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_TRUE(a.V == b.V);
  EXPECT_TRUE(a.F == b.F);
}

/// Same triangles by corner positions (for STL, whose vertex order is first appearance).
void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  for (int f = 0; f < a.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(a.V.row(a.F(f, c)) == b.V.row(b.F(f, c))) << "face " << f;
}

template <typename T>
void put(std::string& s, T v) {  // little-endian append (test hosts are little-endian)
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}
template <typename T>
void put_be(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = sizeof(T); i-- > 0;) s.push_back(b[i]);
}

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

// ---------------------------------------------------------------------------------------------
// Error paths: every message names the file and the problem.

TEST_F(IoTest, MissingFile) {
  for (const std::string name : {"nope.ply", "nope.xyz"}) {
    const std::string f = path(name);
    expect_error<IoError>([&] { read_point_cloud(f); }, f, "does not exist");
  }
  for (const std::string name : {"nope.ply", "nope.off", "nope.obj", "nope.stl"}) {
    const std::string f = path(name);
    expect_error<IoError>([&] { read_mesh(f); }, f, "does not exist");
  }
  const std::string f = path("nope.obj");
  expect_error<IoError>([&] { read_feature_curves(f); }, f, "does not exist");
}

TEST_F(IoTest, EmptyFile) {
  for (const std::string name : {"e.ply", "e.xyz", "e.xyzn", "e.pwn"}) {
    const std::string f = write_raw(name, "");
    expect_error<InvalidInputError>([&] { read_point_cloud(f); }, f, "empty");
  }
  for (const std::string name : {"e.ply", "e.off", "e.obj", "e.stl"}) {
    const std::string f = write_raw(name, "");
    expect_error<InvalidInputError>([&] { read_mesh(f); }, f, "empty");
  }
  const std::string c = write_raw("c.obj", "");
  expect_error<InvalidInputError>([&] { read_feature_curves(c); }, c, "empty");
  const std::string w = write_raw("w.xyz", "\n  \n# only a comment\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(w); }, w, "no points");
}

TEST_F(IoTest, UnreadableOrUnsupportedHeader) {
  const std::string a = write_raw("a.ply", "plx\nformat ascii 1.0\nend_header\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(a); }, a, "not a PLY file");
  const std::string b = write_raw("b.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(b); }, b, "no 'end_header'");
  const std::string c = write_raw("c.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(c); }, c, "unsupported PLY format");
  const std::string d = write_raw("d.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(d); }, d, "unknown PLY property type 'quad'");
  const std::string e = write_raw("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                           "property float y\nend_header\n1 2\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(e); }, e, "x, y, z");
  const std::string f = write_raw("f.off", "OFX\n3 1 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(f); }, f, "not an OFF file");
  const std::string g = write_raw("g.off", "OFF\nthree 1 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(g); }, g, "unreadable OFF header");
  const std::string h = write_raw("h.stl", "garbage");
  expect_error<InvalidInputError>([&] { read_mesh(h); }, h, "too short for a binary STL");
  const std::string i = write_raw("i.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n");
  expect_error<InvalidInputError>([&] { read_mesh(i); }, i, "line 6: facet has 1 vertices");
}

TEST_F(IoTest, UnknownExtension) {
  const std::string f = write_raw("a.foo", "1 2 3\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(f); }, f, "unknown extension '.foo'");
  expect_error<InvalidInputError>([&] { read_mesh(f); }, f, "unknown extension '.foo'");
  const std::string n = path("noext");
  expect_error<InvalidInputError>([&] { write_point_cloud(n, random_cloud(3, false, false)); }, n, "no file extension");
  expect_error<InvalidInputError>([&] { write_mesh(path("m.vrml"), octahedron()); }, "m.vrml", "unknown extension");
  expect_error<InvalidInputError>([&] { write_feature_curves(path("c.ply"), FeatureCurves{}); }, "c.ply", ".obj");
  EXPECT_EQ(file_extension("/a/b.c/Mesh.OBJ"), "obj");
  EXPECT_EQ(file_extension("/a/b.c/mesh"), "");
}

TEST_F(IoTest, MeshVersusPointCloudFormats) {
  const std::string xyz = write_raw("p.xyz", "0 0 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(xyz); }, xyz, "point cloud format, not a mesh format");
  write_mesh(path("m.off"), octahedron());
  expect_error<InvalidInputError>([&] { read_point_cloud(path("m.off")); }, "m.off", "mesh format, not a point cloud");
  expect_error<InvalidInputError>([&] { write_point_cloud(path("x.stl"), random_cloud(3, false, false)); }, "x.stl",
                                  "mesh format");
  expect_error<InvalidInputError>([&] { write_mesh(path("x.xyz"), octahedron()); }, "x.xyz", "point cloud format");
  // PLY holds both: a mesh PLY is refused as a cloud and a cloud PLY as a mesh.
  write_mesh(path("m.ply"), octahedron());
  expect_error<InvalidInputError>([&] { read_point_cloud(path("m.ply")); }, "m.ply", "it is a mesh, not a point cloud");
  write_point_cloud(path("c.ply"), random_cloud(10, true, false));
  expect_error<InvalidInputError>([&] { read_mesh(path("c.ply")); }, "c.ply", "point cloud, not a mesh");
  const std::string off = write_raw("pts.off", "OFF\n2 0 0\n0 0 0\n1 1 1\n");
  expect_error<InvalidInputError>([&] { read_mesh(off); }, off, "no faces");
  const std::string obj = write_raw("pts.obj", "v 0 0 0\nv 1 1 1\n");
  expect_error<InvalidInputError>([&] { read_mesh(obj); }, obj, "no faces");
  const std::string cur = write_raw("cur.obj", "v 0 0 0\nv 1 1 1\nv 1 0 0\nf 1 2 3\n");
  expect_error<InvalidInputError>([&] { read_feature_curves(cur); }, cur, "looks like a mesh");
}

TEST_F(IoTest, FileShorterThanHeader) {
  const std::string a = write_raw("a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                           "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(a); }, a, "after 2 of 3 'vertex'");
  // Binary, truncated in the middle of the vertex block.
  write_point_cloud(path("full.ply"), random_cloud(100, true, true));
  std::string s = [&] {
    std::ifstream is(path("full.ply"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), {});
  }();
  s.resize(s.size() - 49 * 10 - 3);
  const std::string b = write_raw("b.ply", s);
  expect_error<InvalidInputError>([&] { read_point_cloud(b); }, b, "after 89 of 100 'vertex'");
  // Binary mesh truncated inside the faces.
  write_mesh(path("mfull.ply"), octahedron());
  std::string t = [&] {
    std::ifstream is(path("mfull.ply"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), {});
  }();
  t.resize(t.size() - 5);
  const std::string c = write_raw("c.ply", t);
  expect_error<InvalidInputError>([&] { read_mesh(c); }, c, "after 7 of 8 'face'");
  const std::string d = write_raw("d.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(d); }, d, "after 3 of 4 vertices");
  const std::string e = write_raw("e.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_error<InvalidInputError>([&] { read_mesh(e); }, e, "after 1 of 2 faces");
  const std::string f = write_raw("f.pwn", "3\n0 0 0 0 0 1\n1 1 1 0 0 1\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(f); }, f, "header says 3 points, file has 2");
  const std::string g = write_raw("g.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n");
  expect_error<InvalidInputError>([&] { read_mesh(g); }, g, "fewer than 3 vertex indices");
  const std::string h = write_raw("h.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(h); }, h, "file ends inside a facet");
  // Absurd counts are refused before anything is allocated for them.
  const std::string big = "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n0 0 0\n";
  const std::string i = write_raw("i.ply", big);
  expect_error<InvalidInputError>([&] { read_point_cloud(i); }, i, "after 1 of 1000000000000 'vertex'");
  std::string bb = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                   "property float y\nproperty float z\nproperty list uchar int junk\nend_header\n";
  bb += std::string(13, '\0');
  const std::string j = write_raw("j.ply", bb);
  expect_error<InvalidInputError>([&] { read_point_cloud(j); }, j, "after 1 of 4000000000 'vertex'");
  const std::string k = write_raw("k.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                                           "property float x\nproperty float y\nproperty float z\nend_header\n" +
                                               std::string(24, '\0'));
  expect_error<InvalidInputError>([&] { read_point_cloud(k); }, k, "after 2 of 4000000000 'vertex'");
  const std::string l = write_raw("l.off", "OFF\n2000000000 2000000000 0\n0 0 0\n");
  expect_error<InvalidInputError>([&] { read_mesh(l); }, l, "after 1 of 2000000000 vertices");
}

TEST_F(IoTest, DirectoryInsteadOfFile) {
  fs::create_directories(path("d.ply"));
  expect_error<IoError>([&] { read_point_cloud(path("d.ply")); }, "d.ply", "is a directory");
  expect_error<IoError>([&] { read_mesh(path("d.ply")); }, "d.ply", "is a directory");
}

TEST_F(IoTest, NanAndInfCoordinates) {
  const std::string hdr = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n";
  const std::string a = write_raw("a.ply", hdr + "0 0 0\n1 nan 1\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(a); }, a, "vertex 1 has a NaN or Inf coordinate");
  PointCloud c = random_cloud(4, false, false);
  write_point_cloud(path("b.ply"), c);
  {  // overwrite one coordinate of the binary file with +Inf
    std::fstream fsb(path("b.ply"), std::ios::in | std::ios::out | std::ios::binary);
    const std::string all((std::istreambuf_iterator<char>(fsb)), {});
    const std::size_t body = all.find("end_header\n") + 11;
    const double inf = std::numeric_limits<double>::infinity();
    fsb.seekp(static_cast<std::streamoff>(body + 2 * 24 + 8));
    fsb.write(reinterpret_cast<const char*>(&inf), 8);
  }
  expect_error<InvalidInputError>([&] { read_point_cloud(path("b.ply")); }, "b.ply", "vertex 2 has a NaN or Inf");
  const std::string n = write_raw("n.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                           "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                                           "end_header\n0 0 0 0 inf 1\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(n); }, n, "NaN or Inf normal");
  const std::string d = write_raw("d.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
  expect_error<InvalidInputError>([&] { read_mesh(d); }, d, "line 4: vertex 1 has a NaN or Inf");
  const std::string e = write_raw("e.obj", "v 0 0 0\nv 1 0 -nan\nv 0 1 0\nf 1 2 3\n");
  expect_error<InvalidInputError>([&] { read_mesh(e); }, e, "line 2: vertex has a NaN or Inf");
  const std::string f = write_raw("f.xyz", "0 0 0\n1 1 NaN\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(f); }, f, "line 2: NaN or Inf coordinate");
  const std::string g = write_raw("g.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                           "vertex inf 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  expect_error<InvalidInputError>([&] { read_mesh(g); }, g, "line 5: vertex has a NaN or Inf");
  std::string s(80, ' ');
  put(s, std::uint32_t(1));
  for (float v : {0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 1.f, 0.f})
    put(s, v);
  put(s, std::uint16_t(0));
  const std::string h = write_raw("h.stl", s);
  expect_error<InvalidInputError>([&] { read_mesh(h); }, h, "triangle 0 has a NaN or Inf");
  const std::string i = write_raw("i.obj", "v 0 0 0\nv inf 0 0\nl 1 2\n");
  expect_error<InvalidInputError>([&] { read_feature_curves(i); }, i, "line 2: vertex has a NaN or Inf");
  const std::string j = write_raw("j.xyz", "0 0 zero\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(j); }, j, "'zero' is not a number");
}

TEST_F(IoTest, FaceIndexOutOfRange) {
  const std::string a = write_raw("a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                           "property float y\nproperty float z\nelement face 1\n"
                                           "property list uchar int vertex_indices\nend_header\n"
                                           "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  expect_error<InvalidInputError>([&] { read_mesh(a); }, a, "vertex index 3 out of range [0, 3)");
  const std::string b = write_raw("b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  expect_error<InvalidInputError>([&] { read_mesh(b); }, b, "line 6: face 0 has vertex index -1 out of range");
  const std::string c = write_raw("c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
  expect_error<InvalidInputError>([&] { read_mesh(c); }, c, "line 5: face has vertex index 4 out of range 1..3");
  const std::string d = write_raw("d.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
  expect_error<InvalidInputError>([&] { read_mesh(d); }, d, "line 4: relative vertex index -4 out of range");
  const std::string e = write_raw("e.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expect_error<InvalidInputError>([&] { read_mesh(e); }, e, "indices start at 1");
  const std::string f = write_raw("f.obj", "v 0 0 0\nv 1 0 0\nl 1 3\n");
  expect_error<InvalidInputError>([&] { read_feature_curves(f); }, f, "line 3: vertex index 3 out of range 1..2");
  const std::string g = write_raw("g.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  expect_error<InvalidInputError>([&] { read_mesh(g); }, g, "face has 2 vertices");
}

TEST_F(IoTest, BinaryStlSizeMismatch) {
  write_mesh(path("ok.stl"), octahedron());
  std::string s = [&] {
    std::ifstream is(path("ok.stl"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(is), {});
  }();
  const std::string a = write_raw("a.stl", s.substr(0, s.size() - 7));
  expect_error<InvalidInputError>([&] { read_mesh(a); }, a, "binary STL size 477 bytes does not match its triangle count 8");
  const std::string b = write_raw("b.stl", s + "xx");
  expect_error<InvalidInputError>([&] { read_mesh(b); }, b, "expected 84 + 50 * 8 = 484 bytes");
  // A binary STL whose header starts with "solid" but whose size is off is still diagnosed as binary.
  std::string t = "solid";
  t += s.substr(5, s.size() - 5 - 50);
  const std::string c = write_raw("c.stl", t);
  expect_error<InvalidInputError>([&] { read_mesh(c); }, c, "binary STL size 434 bytes does not match");
}

TEST_F(IoTest, BadLabels) {
  const std::string a = write_raw("a.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                           "property float y\nproperty float z\nproperty uchar label\n"
                                           "end_header\n0 0 0 7\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(a); }, a, "label 7");
  const std::string b = write_raw("b.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                           "property float y\nproperty float z\nproperty float label\n"
                                           "end_header\n0 0 0 1.5\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(b); }, b, "not an integer");
}

TEST_F(IoTest, FailedWritesLeaveNoFile) {
  PointCloud bad = random_cloud(10, true, true);
  bad.P(3, 1) = std::nan("");
  for (const std::string name : {"c.ply", "c.xyz", "c.xyzn"})
    expect_error<InvalidInputError>([&] { write_point_cloud(path(name), bad); }, name, "NaN or Inf");
  PointCloud nolabel = random_cloud(10, false, false);
  expect_error<InvalidInputError>([&] { write_point_cloud(path("c.pwn"), nolabel); }, "c.pwn", "no normals");
  TriangleMesh m = octahedron();
  m.F(2, 1) = 6;
  for (const std::string name : {"m.ply", "m.off", "m.obj", "m.stl"})
    expect_error<InvalidInputError>([&] { write_mesh(path(name), m); }, name, "out of range");
  FeatureCurves fc;
  fc.curves.push_back(Points(1, 3));
  fc.curves.back() << 0, 0, 0;
  expect_error<InvalidInputError>([&] { write_feature_curves(path("f.obj"), fc); }, "f.obj", "at least 2");
  EXPECT_EQ(file_count(), 0u);
  // A missing folder: IoError naming the file.
  const std::string missing = path("no/such/dir/c.ply");
  expect_error<IoError>([&] { write_point_cloud(missing, random_cloud(3, false, false)); }, missing, "cannot create");
  expect_error<IoError>([&] { write_mesh(path("no/m.obj"), octahedron()); }, "no/m.obj", "cannot create");
  // An existing file survives a failed overwrite, byte for byte.
  write_point_cloud(path("keep.ply"), random_cloud(20, false, false));
  const auto size = fs::file_size(path("keep.ply"));
  EXPECT_THROW(write_point_cloud(path("keep.ply"), bad), InvalidInputError);
  EXPECT_EQ(fs::file_size(path("keep.ply")), size);
  EXPECT_EQ(read_point_cloud(path("keep.ply")).size(), 20);
  EXPECT_EQ(file_count(), 1u);
}

std::string slurp(const std::string& f) {
  std::ifstream is(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), {});
}

// Every truncation and random byte corruption of a valid file either reads (ASCII files cut at a
// line end are still well formed) or throws InvalidInputError; nothing else (no crash, no
// bad_alloc, no other exception). Run under the sanitizer build this also checks memory safety.
TEST_F(IoTest, TruncatedOrCorruptedFilesFailCleanly) {
  const PointCloud c = random_cloud(6, true, true);
  write_point_cloud(path("c.ply"), c);
  write_point_cloud(path("a.ply"), c, PlyEncoding::Ascii);
  write_point_cloud(path("c.xyzn"), c);
  const TriangleMesh m = octahedron();
  write_mesh(path("m.ply"), m);
  write_mesh(path("n.ply"), m, PlyEncoding::Ascii);
  write_mesh(path("m.off"), m);
  write_mesh(path("m.obj"), m);
  write_mesh(path("m.stl"), m);
  write_mesh(path("n.stl"), m, PlyEncoding::Ascii);
  FeatureCurves fc;
  fc.curves.push_back(m.V.topRows(4));
  write_feature_curves(path("f.obj"), fc);
  std::mt19937 rng(11);
  int failures = 0, reads = 0;
  const auto attempt = [&](const std::string& name, const std::string& bytes, int kind) {
    const std::string f = write_raw("t_" + name, bytes);
    try {
      if (kind == 0) read_point_cloud(f);
      else if (kind == 1) read_mesh(f);
      else read_feature_curves(f);
      ++reads;
    } catch (const InvalidInputError&) {
      ++failures;
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": unexpected exception " << e.what();
    }
  };
  const std::vector<std::pair<std::string, int>> files = {{"c.ply", 0}, {"a.ply", 0}, {"c.xyzn", 0}, {"m.ply", 1},
                                                          {"n.ply", 1}, {"m.off", 1}, {"m.obj", 1}, {"m.stl", 1},
                                                          {"n.stl", 1}, {"f.obj", 2}};
  for (const auto& [name, kind] : files) {
    const std::string full = slurp(path(name));
    for (std::size_t len = 1; len < full.size(); len += 1 + len / 16) attempt(name, full.substr(0, len), kind);
    for (int rep = 0; rep < 200; ++rep) {
      std::string bad = full;
      for (int k = 0; k < 3; ++k) bad[rng() % bad.size()] = static_cast<char>(rng() % 256);
      attempt(name, bad, kind);
    }
  }
  RecordProperty("refused", failures);
  RecordProperty("read", reads);
  EXPECT_GT(failures, 1000);  // most damaged files are refused
  EXPECT_GT(reads, 0);        // and some (a changed digit, an ASCII cut at a line end) still read
}

TEST_F(IoTest, BinaryPly100kIsFast) {
  const PointCloud c = random_cloud(100000, true, true, 7);
  const std::string f = path("big.ply");
  double best_w = 1e9, best_r = 1e9;
  for (int rep = 0; rep < 3; ++rep) {
    Stopwatch sw;
    write_point_cloud(f, c);
    best_w = std::min(best_w, sw.seconds());
    sw = Stopwatch();
    const PointCloud r = read_point_cloud(f);
    best_r = std::min(best_r, sw.seconds());
    ASSERT_EQ(r.size(), 100000);
    if (rep == 0) expect_same_cloud(r, c);
  }
  RecordProperty("write_s", std::to_string(best_w));
  RecordProperty("read_s", std::to_string(best_r));
  // Target is well under 0.1 s each; the bound is loose because the machine is shared.
  EXPECT_LT(best_w, 0.25);
  EXPECT_LT(best_r, 0.25);
}

}  // namespace
}  // namespace rfeps
