#pragma once
// Shared by the core I/O tests (test_io.cpp: round trips and hand-written files;
// test_io_errors.cpp: error paths): a per-test temporary folder, random clouds and meshes, and
// byte helpers for hand-written binary files.
#include "core/errors.h"
#include "core/io.h"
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

namespace rfeps::test_io {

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
inline void expect_error(const std::function<void()>& f, const std::string& file, const std::string& needle) {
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

inline PointCloud random_cloud(int n, bool normals, bool labels, unsigned seed = 1) {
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
inline TriangleMesh octahedron() {
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 1.5, 0, 0, -1.5, 0, 0, 0, 2.25, 0, 0, -2.25, 0, 0, 0, 0.125, 0, 0, -0.125;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  return m;
}

/// A mesh with arbitrary doubles (not float-representable).
inline TriangleMesh random_mesh(unsigned seed) {
  TriangleMesh m = octahedron();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) m.V(i, k) += u(rng) * M_PI;
  return m;
}

inline void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.P.rows(), b.P.rows());
  EXPECT_TRUE(a.P == b.P);
  ASSERT_EQ(a.N.rows(), b.N.rows());
  EXPECT_TRUE(a.N == b.N);
  EXPECT_EQ(a.labels, b.labels);
}

inline void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_TRUE(a.V == b.V);
  EXPECT_TRUE(a.F == b.F);
}

/// Same triangles by corner positions (for STL, whose vertex order is first appearance).
inline void expect_same_geometry(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  for (int f = 0; f < a.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(a.V.row(a.F(f, c)) == b.V.row(b.F(f, c))) << "face " << f;
}

template <typename T>
inline void put(std::string& s, T v) {  // little-endian append (test hosts are little-endian)
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}
template <typename T>
inline void put_be(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = sizeof(T); i-- > 0;) s.push_back(b[i]);
}

}  // namespace rfeps::test_io
