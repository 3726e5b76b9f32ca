#include "tests/core/io_test_fixture.h"

namespace rfeps {
namespace {

using namespace test_io;

// The error-path tests as their own suite (gtest ties a suite name to one fixture class).
class IoErrorTest : public IoTest {};

// ---------------------------------------------------------------------------------------------
// Error paths: every message names the file and the problem.

TEST_F(IoErrorTest, MissingFile) {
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

TEST_F(IoErrorTest, EmptyFile) {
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

TEST_F(IoErrorTest, UnreadableOrUnsupportedHeader) {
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

TEST_F(IoErrorTest, UnknownExtension) {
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

TEST_F(IoErrorTest, MeshVersusPointCloudFormats) {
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

TEST_F(IoErrorTest, FileShorterThanHeader) {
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

TEST_F(IoErrorTest, DirectoryInsteadOfFile) {
  fs::create_directories(path("d.ply"));
  expect_error<IoError>([&] { read_point_cloud(path("d.ply")); }, "d.ply", "is a directory");
  expect_error<IoError>([&] { read_mesh(path("d.ply")); }, "d.ply", "is a directory");
}

TEST_F(IoErrorTest, NanAndInfCoordinates) {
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

TEST_F(IoErrorTest, FaceIndexOutOfRange) {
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

TEST_F(IoErrorTest, BinaryStlSizeMismatch) {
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

TEST_F(IoErrorTest, BadLabels) {
  const std::string a = write_raw("a.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                           "property float y\nproperty float z\nproperty uchar label\n"
                                           "end_header\n0 0 0 7\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(a); }, a, "label 7");
  const std::string b = write_raw("b.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                           "property float y\nproperty float z\nproperty float label\n"
                                           "end_header\n0 0 0 1.5\n");
  expect_error<InvalidInputError>([&] { read_point_cloud(b); }, b, "not an integer");
}

TEST_F(IoErrorTest, FailedWritesLeaveNoFile) {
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
TEST_F(IoErrorTest, TruncatedOrCorruptedFilesFailCleanly) {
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

}  // namespace
}  // namespace rfeps
