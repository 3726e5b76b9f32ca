#include "acquisition/acquisition.h"
#include "core/errors.h"
#include "gt/shapes.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

namespace rfeps::acquisition {
namespace {

using nlohmann::json;

TriangleMesh cube() { return gt::make_shape("cube").mesh; }

// Distance of p to the surface of the cube [-0.5, 0.5]^3.
double cube_distance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(0.5);
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : -q.maxCoeff();
}

AcquisitionSpec spec(const std::string& text) { return parse_acquisition(json::parse(text), "acq"); }

TEST(Scan, OneViewSeesExactlyTheFacesTurnedTowardsIt) {
  // From (1, 0.5, 0.3): the +x, +y and +z faces are visible, the other three are not.
  const AcquisitionSpec s = spec(R"({"kind": "scan", "viewpoints": [[1, 0.5, 0.3]], "ray_noise": 0,
                                     "grazing_start_deg": 89, "grazing_max_deg": 89.9})");
  const AcquiredCloud a = acquire(cube(), 20000, s, 7);
  ASSERT_EQ(a.cloud.P.rows(), 20000);
  int front[3] = {0, 0, 0};
  for (Eigen::Index i = 0; i < a.cloud.P.rows(); ++i) {
    const Eigen::Vector3d n = a.cloud.N.row(i);
    // Every point is on a face whose outward normal has a positive component towards the sensor.
    ASSERT_GT(n.dot(Eigen::Vector3d(1, 0.5, 0.3)), 0.0) << "point on a back face: " << a.cloud.P.row(i);
    for (int k = 0; k < 3; ++k)
      if (n(k) > 0.5) ++front[k];
    EXPECT_EQ(a.view[static_cast<std::size_t>(i)], 0);
    EXPECT_GT(a.sensor.row(i).dot(n.transpose()), 0.0);
  }
  // All three front faces are seen; the face facing the sensor most gets the most points.
  EXPECT_GT(front[0], front[1]);
  EXPECT_GT(front[1], front[2]);
  EXPECT_GT(front[2], 500);
}

TEST(Scan, WithoutNoiseAndMisregistrationEveryPointIsOnTheSurface) {
  const AcquisitionSpec s = spec(R"({"kind": "scan", "views": 12, "ray_noise": 0})");
  const AcquiredCloud a = acquire(cube(), 30000, s, 3);
  ASSERT_EQ(a.cloud.P.rows(), 30000);
  double worst = 0;
  for (Eigen::Index i = 0; i < a.cloud.P.rows(); ++i) worst = std::max(worst, std::abs(cube_distance(a.cloud.P.row(i))));
  EXPECT_LT(worst, 1e-12);
  // 12 views around the cube see all six faces.
  int faces[6] = {0, 0, 0, 0, 0, 0};
  for (Eigen::Index i = 0; i < a.cloud.N.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (a.cloud.N(i, k) > 0.5) ++faces[k];
      if (a.cloud.N(i, k) < -0.5) ++faces[3 + k];
    }
  for (int f = 0; f < 6; ++f) EXPECT_GT(faces[f], 2000) << "face " << f;
  EXPECT_EQ(a.stats["scan"]["views"], 12);
}

TEST(Scan, NoiseRunsAlongTheRayAndMisregistrationMovesWholeViews) {
  // Noise only: every point stays on its ray (the sensor direction) through the surface.
  const AcquiredCloud noisy = acquire(cube(), 20000, spec(R"({"kind": "scan", "views": 6, "ray_noise": 0.002})"), 5);
  double mean_abs = 0;
  for (Eigen::Index i = 0; i < noisy.cloud.P.rows(); ++i) mean_abs += std::abs(cube_distance(noisy.cloud.P.row(i)));
  mean_abs /= static_cast<double>(noisy.cloud.P.rows());
  const double diag = std::sqrt(3.0);
  EXPECT_GT(mean_abs, 0.3 * 0.002 * diag);  // noise present, of the order of sigma (grows off-axis)
  EXPECT_LT(mean_abs, 5.0 * 0.002 * diag);
  // Misregistration: each view is moved rigidly; the points leave the surface by about the motion.
  const AcquiredCloud moved =
      acquire(cube(), 20000, spec(R"({"kind": "scan", "views": 6, "ray_noise": 0, "rotation_deg": 1, "translation": 0.005})"), 5);
  double off = 0;
  for (Eigen::Index i = 0; i < moved.cloud.P.rows(); ++i) off += std::abs(cube_distance(moved.cloud.P.row(i)));
  off /= static_cast<double>(moved.cloud.P.rows());
  EXPECT_GT(off, 1e-3);
  // Dropout at grazing angles: no point seen at more than 50 degrees.
  const AcquiredCloud steep = acquire(cube(), 5000, spec(R"({"kind": "scan", "views": 6, "ray_noise": 0,
      "grazing_start_deg": 40, "grazing_max_deg": 50})"), 5);
  for (Eigen::Index i = 0; i < steep.cloud.P.rows(); ++i) {
    const double c = steep.cloud.N.row(i).dot(steep.sensor.row(i));
    // (sensor directions differ slightly from the ray directions only by round-off here)
    ASSERT_GT(c, std::cos(50.5 * M_PI / 180)) << i;
  }
}

TEST(Outliers, FractionIsExactAndUniformOutliersFillTheBox) {
  const AcquiredCloud a = acquire(cube(), 10000, spec(R"({"kind": "outliers", "fraction": 0.05})"), 9);
  ASSERT_EQ(a.cloud.P.rows(), 10000);
  std::size_t count = 0, off_surface = 0;
  for (std::size_t i = 0; i < a.outlier.size(); ++i) {
    const Eigen::Vector3d p = a.cloud.P.row(static_cast<Eigen::Index>(i));
    if (!a.outlier[i]) {
      EXPECT_LT(std::abs(cube_distance(p)), 1e-12);
      continue;
    }
    ++count;
    EXPECT_LE(p.cwiseAbs().maxCoeff(), 0.5 + 0.05 * std::sqrt(3.0) + 1e-12);
    if (std::abs(cube_distance(p)) > 0.01) ++off_surface;
  }
  EXPECT_EQ(count, 500u);
  EXPECT_GT(off_surface, 400u);  // uniform in the box: most are far from the surface
  // "near": within near_distance of the surface.
  const AcquiredCloud b = acquire(cube(), 10000, spec(R"({"kind": "outliers", "fraction": 0.1, "mode": "near", "near_distance": 0.01})"), 9);
  for (std::size_t i = 0; i < b.outlier.size(); ++i)
    if (b.outlier[i]) EXPECT_LE(std::abs(cube_distance(b.cloud.P.row(static_cast<Eigen::Index>(i)))), 0.01 * std::sqrt(3.0) + 1e-12);
}

TEST(Density, RatioAlongTheAxisIsMetWithinSamplingError) {
  const AcquiredCloud a = acquire(cube(), 60000, spec(R"({"kind": "density", "mode": "axis", "ratio": 8, "axis": 0})"), 2);
  ASSERT_EQ(a.cloud.P.rows(), 60000);
  // On the four faces parallel to x (equal area per x-bin), the weight 1 + 7 t: first and last
  // tenth in the ratio (1 + 7 * 0.95) / (1 + 7 * 0.05).
  double lo = 0, hi = 0;
  for (Eigen::Index i = 0; i < a.cloud.P.rows(); ++i) {
    if (std::abs(a.cloud.N(i, 0)) > 0.5) continue;  // the two end faces
    const double t = a.cloud.P(i, 0) + 0.5;
    if (t < 0.1) ++lo;
    if (t > 0.9) ++hi;
  }
  const double expected = (1 + 7 * 0.95) / (1 + 7 * 0.05);
  EXPECT_NEAR(hi / lo, expected, 0.1 * expected) << lo << " " << hi;
}

TEST(Holes, NoPointNearAHoleCentre) {
  const AcquiredCloud a = acquire(cube(), 20000, spec(R"({"kind": "holes", "count": 4, "radius": 0.08})"), 4);
  ASSERT_EQ(a.cloud.P.rows(), 20000);
  const json& centres = a.stats["holes"]["centres"];
  ASSERT_EQ(centres.size(), 4u);
  const double r = 0.08 * std::sqrt(3.0);
  for (const json& c : centres) {
    const Eigen::Vector3d q(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
    EXPECT_LT(std::abs(cube_distance(q)), 1e-12);
    for (Eigen::Index i = 0; i < a.cloud.P.rows(); ++i) ASSERT_GT((Eigen::Vector3d(a.cloud.P.row(i)) - q).norm(), r);
  }
}

TEST(Acquisition, SameSeedSamePointsOnOneAndTwoThreads) {
  for (const char* text : {R"({"kind": "scan", "views": 5, "ray_noise": 0.001, "rotation_deg": 0.5, "outliers": {"fraction": 0.02}})",
                           R"({"kind": "density", "mode": "patches", "ratio": 5})", R"({"kind": "holes"})",
                           R"({"kind": "outliers", "mode": "near"})"}) {
    const AcquisitionSpec s = spec(text);
    omp_set_num_threads(1);
    const AcquiredCloud a = acquire(cube(), 8000, s, 11);
    omp_set_num_threads(2);
    const AcquiredCloud b = acquire(cube(), 8000, s, 11);
    EXPECT_EQ(a.cloud.P, b.cloud.P) << text;
    EXPECT_EQ(a.cloud.N, b.cloud.N) << text;
    const AcquiredCloud c = acquire(cube(), 8000, s, 12);
    EXPECT_NE(a.cloud.P, c.cloud.P) << text;
  }
}

TEST(Acquisition, BadSpecsNameTheKey) {
  const auto bad = [](const std::string& text, const std::string& part) {
    try {
      parse_acquisition(json::parse(text), "x.json: acquisition");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  bad(R"({"views": 3})", "x.json: acquisition.kind: required");
  bad(R"({"kind": "laser"})", "acquisition.kind: 'laser' is not one of");
  bad(R"({"kind": "scan", "view": 3})", "acquisition.view: unknown key");
  bad(R"({"kind": "scan", "views": 0})", "acquisition.views: 0 is outside [1, 1000]");
  bad(R"({"kind": "scan", "distance": 0.2})", "acquisition.distance");
  bad(R"({"kind": "outliers", "fraction": 1.5})", "acquisition.fraction");
  bad(R"({"kind": "scan", "outliers": {"fraction": 0.1, "kind": "x"}})", "acquisition.outliers.kind: unknown key");
  bad(R"({"kind": "density", "mode": "spiral"})", "acquisition.mode: 'spiral'");
  bad(R"({"kind": "scan", "viewpoints": [[0, 0, 0]]})", "acquisition.viewpoints[0]: must be a non-zero direction");
  EXPECT_THROW(acquire(TriangleMesh{}, 10, AcquisitionSpec{}, 1), InvalidInputError);
  EXPECT_THROW(acquire(cube(), 0, AcquisitionSpec{}, 1), InvalidInputError);
  // A scan whose sensors sit inside the part see its inside: allowed only outside (distance > 0.5).
  // Round trip of the hashed form.
  const AcquisitionSpec s = spec(R"({"kind": "scan", "views": 3, "outliers": {"fraction": 0.01}})");
  EXPECT_EQ(to_json(parse_acquisition(to_json(s), "rt")), to_json(s));
}

}  // namespace
}  // namespace rfeps::acquisition
