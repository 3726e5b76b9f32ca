#include "core/errors.h"
#include "core/random.h"
#include "gt/sampling.h"
#include "gt/shapes.h"
#include "gt_test_util.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numeric>

namespace rfeps::gt {
namespace {

using testing::chi2_critical;
using testing::face_area;

// Chi-square statistic of per-bin counts against expectations proportional to `weight`.
double chi2(const std::vector<double>& count, const std::vector<double>& weight, double n) {
  const double W = std::accumulate(weight.begin(), weight.end(), 0.0);
  double x = 0;
  for (std::size_t b = 0; b < count.size(); ++b) {
    const double e = n * weight[b] / W;
    x += (count[b] - e) * (count[b] - e) / e;
  }
  return x;
}

// Faces grouped into `bins` bins of consecutive faces (so every bin expects many samples).
struct Binned {
  std::vector<double> area, count;
};
Binned bin_counts(const TriangleMesh& m, const std::vector<int>& face, int bins) {
  Binned b;
  b.area.assign(static_cast<std::size_t>(bins), 0.0);
  b.count.assign(static_cast<std::size_t>(bins), 0.0);
  const Eigen::Index nf = m.F.rows();
  auto bin_of = [&](Eigen::Index f) { return static_cast<std::size_t>(f * bins / nf); };
  for (Eigen::Index f = 0; f < nf; ++f) b.area[bin_of(f)] += face_area(m, f);
  for (int f : face) b.count[bin_of(f)] += 1;
  return b;
}

TEST(Sampling, PointsLieOnTheirSourceFaceWithItsNormal) {
  for (const char* name : {"cube", "block", "cylinder", "wedge30"}) {
    const ShapeModel m = make_shape(name);
    const SurfaceSamples s = sample_surface(m.mesh, 20000, 7);
    ASSERT_EQ(s.P.rows(), 20000);
    ASSERT_EQ(s.N.rows(), 20000);
    ASSERT_EQ(s.face.size(), 20000u);
    double worst = 0, worst_n = 0;
    for (Eigen::Index i = 0; i < s.P.rows(); ++i) {
      const int f = s.face[static_cast<std::size_t>(i)];
      ASSERT_GE(f, 0);
      ASSERT_LT(f, m.mesh.F.rows());
      const Eigen::Vector3d A = m.mesh.V.row(m.mesh.F(f, 0)).transpose();
      const Eigen::Vector3d B = m.mesh.V.row(m.mesh.F(f, 1)).transpose();
      const Eigen::Vector3d C = m.mesh.V.row(m.mesh.F(f, 2)).transpose();
      worst = std::max(worst, testing::point_triangle_distance(s.P.row(i).transpose(), A, B, C));
      const Eigen::Vector3d n = (B - A).cross(C - A).normalized();
      worst_n = std::max(worst_n, (s.N.row(i).transpose() - n).norm());
    }
    EXPECT_LT(worst, 1e-9) << name;
    EXPECT_LT(worst_n, 1e-12) << name;
  }
}

TEST(Sampling, CubeNormalsPointOutward) {
  const ShapeModel m = make_shape("cube");
  const SurfaceSamples s = sample_surface(m.mesh, 5000, 3);
  for (Eigen::Index i = 0; i < s.P.rows(); ++i) EXPECT_GT(s.P.row(i).dot(s.N.row(i)), 0.49);
}

TEST(Sampling, PerFaceCountsAreUniformByArea) {
  const double n = 100000;
  // Few faces of very different areas (wedge30: caps, walls), and many faces grouped in bins.
  for (const char* name : {"wedge30", "lbracket", "block", "cylinder", "sphere"}) {
    const ShapeModel m = make_shape(name);
    const SurfaceSamples s = sample_surface(m.mesh, static_cast<std::size_t>(n), 11);
    const int bins = static_cast<int>(std::min<Eigen::Index>(m.mesh.F.rows(), 100));
    const Binned b = bin_counts(m.mesh, s.face, bins);
    const double x = chi2(b.count, b.area, n);
    EXPECT_LT(x, chi2_critical(bins - 1)) << name << ": chi2 " << x << " with " << bins - 1 << " dof";
  }
}

TEST(Sampling, ChiSquareTestRejectsSamplingByFaceIndex) {
  // The check above has power: faces drawn uniformly by index (not by area) are rejected.
  const ShapeModel m = make_shape("wedge30");
  const Eigen::Index nf = m.mesh.F.rows();
  std::vector<int> face(100000);
  for (std::size_t i = 0; i < face.size(); ++i) {
    SplitMix64 rng(derive_seed(1, 2, i));
    face[i] = static_cast<int>(rng.uniform() * static_cast<double>(nf));
  }
  const Binned b = bin_counts(m.mesh, face, static_cast<int>(nf));
  EXPECT_GT(chi2(b.count, b.area, 100000.0), 10 * chi2_critical(static_cast<double>(nf - 1)));
}

TEST(Sampling, UniformWithinATriangle) {
  // Barycentric uniformity: the fraction of samples in the sub-triangle near vertex A with
  // edges scaled by 1/2 is 1/4; the mean is the centroid.
  TriangleMesh t;
  t.V.resize(3, 3);
  t.V << 0, 0, 0, 2, 0, 0, 0, 1, 0;
  t.F.resize(1, 3);
  t.F << 0, 1, 2;
  const std::size_t n = 200000;
  const SurfaceSamples s = sample_surface(t, n, 5);
  double near_a = 0;
  for (Eigen::Index i = 0; i < s.P.rows(); ++i) near_a += (s.P(i, 0) / 2 + s.P(i, 1)) < 0.5;
  const double sd = std::sqrt(0.25 * 0.75 / n);
  EXPECT_NEAR(near_a / n, 0.25, 5 * sd);
  const Eigen::RowVector3d mean = s.P.colwise().mean();
  EXPECT_NEAR(mean[0], 2.0 / 3, 0.01);
  EXPECT_NEAR(mean[1], 1.0 / 3, 0.01);
  EXPECT_EQ(mean[2], 0.0);
}

TEST(Sampling, ZeroAreaFacesAreNeverPicked) {
  TriangleMesh t;
  t.V.resize(5, 3);
  t.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0;
  t.F.resize(3, 3);
  t.F << 0, 1, 3, 0, 1, 2, 1, 3, 4;  // first and last are collinear (zero area)
  const SurfaceSamples s = sample_surface(t, 10000, 9);
  for (int f : s.face) EXPECT_EQ(f, 1);
}

TEST(Sampling, SameSeedSameSamplesWhateverTheThreadCount) {
  const ShapeModel m = make_shape("block");
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const SurfaceSamples a = sample_surface(m.mesh, 30000, 42);
  Points na = a.P;
  add_gaussian_noise(na, 0.01, 42);
  omp_set_num_threads(2);
  const SurfaceSamples b = sample_surface(m.mesh, 30000, 42);
  Points nb = b.P;
  add_gaussian_noise(nb, 0.01, 42);
  const SurfaceSamples c = sample_surface(m.mesh, 30000, 42);
  omp_set_num_threads(saved);
  EXPECT_TRUE(a.P == b.P);
  EXPECT_TRUE(a.N == b.N);
  EXPECT_EQ(a.face, b.face);
  EXPECT_TRUE(na == nb);
  EXPECT_TRUE(b.P == c.P);
  const SurfaceSamples d = sample_surface(m.mesh, 30000, 43);
  EXPECT_FALSE(a.P == d.P);
  // A prefix of a larger run is the smaller run (one stream per sample).
  const SurfaceSamples e = sample_surface(m.mesh, 1000, 42);
  EXPECT_TRUE(e.P == a.P.topRows(1000));
}

TEST(Noise, HasTheRequestedSigmaAndZeroMean) {
  const Eigen::Index n = 200000;
  for (double sigma : {0.001, 0.01, 0.5}) {
    Points P = Points::Zero(n, 3);
    add_gaussian_noise(P, sigma, 123);
    for (int c = 0; c < 3; ++c) {
      const double mean = P.col(c).mean();
      const double sd = std::sqrt((P.col(c).array() - mean).square().sum() / (n - 1));
      EXPECT_NEAR(sd / sigma, 1.0, 0.01) << sigma;            // se of sd ~ 1/sqrt(2n) = 0.0016
      EXPECT_LT(std::abs(mean), 5 * sigma / std::sqrt(double(n))) << sigma;
    }
    // Coordinates are independent.
    const double cxy = (P.col(0).array() * P.col(1).array()).mean() / (sigma * sigma);
    EXPECT_LT(std::abs(cxy), 0.02);
  }
  Points Q = Points::Ones(10, 3);
  add_gaussian_noise(Q, 0.0, 1);
  EXPECT_TRUE(Q == Points::Ones(10, 3));
  EXPECT_THROW(add_gaussian_noise(Q, -1, 1), InvalidInputError);
  EXPECT_THROW(add_gaussian_noise(Q, std::nan(""), 1), InvalidInputError);
  Points R = Points::Zero(1000, 3), S = Points::Zero(1000, 3);
  add_gaussian_noise(R, 0.1, 1);
  add_gaussian_noise(S, 0.1, 2);
  EXPECT_FALSE(R == S);
}

TEST(Noise, SigmaIsLevelTimesBoundingBoxDiagonal) {
  const ShapeModel cube = make_shape("cube");
  EXPECT_NEAR(noise_sigma(0.005, cube.mesh.V), 0.005 * std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(noise_sigma(0.01, make_shape("block").mesh.V), 0.01 * std::sqrt(1 + 0.36 + 0.25), 1e-12);
  EXPECT_EQ(noise_sigma(0.0, cube.mesh.V), 0.0);
  EXPECT_THROW(noise_sigma(-0.01, cube.mesh.V), InvalidInputError);
  EXPECT_THROW(noise_sigma(std::nan(""), cube.mesh.V), InvalidInputError);
}

TEST(Sampling, BadMeshesThrow) {
  TriangleMesh empty;
  EXPECT_THROW(sample_surface(empty, 10, 1), InvalidInputError);
  TriangleMesh flat;
  flat.V.resize(3, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  flat.F.resize(1, 3);
  flat.F << 0, 1, 2;
  EXPECT_THROW(sample_surface(flat, 10, 1), InvalidInputError);
  TriangleMesh bad = make_shape("cube").mesh;
  bad.F(0, 0) = 99;
  EXPECT_THROW(sample_surface(bad, 10, 1), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::gt
