#include "baselines/rimls.h"

#include "baselines_test_util.h"
#include "core/errors.h"
#include "gt/mesh_checks.h"

#include <gtest/gtest.h>

namespace rfeps::baselines {
namespace {

using testing::mean_sq_distance;
using testing::mesh_chamfer;
using testing::sampled;
using testing::sampling_chamfer;

// Clean sphere with exact normals: for a sample p_j near x on a sphere of radius R,
// (x - p_j).n_j = -d_j^2 / (2R) + O(d^4), so f vanishes at radius R + eps with
// eps = E_w[d^2] / (2R), and for phi = (1 - d^2/h^2)^4 on a uniform disk
// E_w[d^2] = h^2 B(2,5) / B(1,5) = h^2 / 6: eps = h^2 / (12 R). The projection must land at that
// offset: the mean radial offset within eps / 2 of eps, and |r - R| <= 2 eps everywhere (the
// weights of a random sample fluctuate around the uniform-disk value).
TEST(Rimls, SphereProjectionStaysOnSphere) {
  const PointCloud in = sampled("sphere", 6000, 0.0, 21);
  RimlsParams p;
  p.use_input_normals = true;
  const RimlsConsolidationResult r = rimls_consolidate(in, p);
  EXPECT_EQ(r.failed, 0u);
  const double R = 0.5, h = p.h * r.delta, eps = h * h / (12 * R);
  double mean_off = 0, worst = 0;
  for (Eigen::Index i = 0; i < r.cloud.size(); ++i) {
    const double off = r.cloud.P.row(i).norm() - R;
    mean_off += off;
    worst = std::max(worst, std::abs(off));
    ASSERT_GT(r.cloud.N.row(i).dot(r.cloud.P.row(i)) / R, 0.99);  // normal = radial direction
  }
  mean_off /= double(r.cloud.size());
  EXPECT_NEAR(mean_off, eps, 0.5 * eps) << "h = " << h;
  EXPECT_LT(worst, 2 * eps);
}

class RimlsOnShape : public ::testing::TestWithParam<std::string> {};

// 0.5% noise, normals estimated (PCA + MST, the paper's protocol): projection lowers the mean
// squared distance to the true surface.
TEST_P(RimlsOnShape, NoisyConsolidationMovesCloser) {
  const std::string shape = GetParam();
  const PointCloud in = sampled(shape, 6000, 0.005, 23);
  const RimlsConsolidationResult r = rimls_consolidate(in, RimlsParams{});
  EXPECT_EQ(r.failed, 0u);
  EXPECT_EQ(r.cloud.size(), in.size());
  const double before = mean_sq_distance(in.P, shape), after = mean_sq_distance(r.cloud.P, shape);
  EXPECT_LT(after, 0.5 * before) << shape << ": " << before << " -> " << after;
}

// Reconstruction from clean samples with exact normals: a closed, outward 2-manifold whose CD to
// the GT (10K samples each) is within the two-sampling floor 2A/(pi n) plus the smoothing error.
// The RIMLS surface rounds sharp edges over a band of width ~h, deviating by at most ~h/4 there
// (the sphere has no edges: bias h^2/(12R) only); a band of area 12 x 2h on the cube (area 6)
// gives <= 2 x (4h) x (h/4)^2 = h^3/2 of extra CD.
TEST_P(RimlsOnShape, ReconstructionIsClosedAndClose) {
  const std::string shape = GetParam();
  const PointCloud in = sampled(shape, 8000, 0.0, 25);
  const RimlsMeshResult r = rimls_reconstruct(in);
  const gt::MeshReport rep = gt::check_mesh(r.mesh);
  EXPECT_TRUE(rep.closed_manifold()) << shape << ": boundary " << rep.boundary_edges
                                     << ", nonmanifold " << rep.nonmanifold_edges
                                     << ", degenerate " << rep.degenerate_faces;
  EXPECT_EQ(rep.components, 1u);  // after dropping the sub-1% bubbles (min_component_fraction)
  const gt::ShapeModel gtm = gt::make_shape(shape);
  const double gt_volume = gt::check_mesh(gtm.mesh).signed_volume;
  EXPECT_NEAR(rep.signed_volume, gt_volume, 0.05 * gt_volume);
  const std::size_t n = 10000;
  const double h = RimlsMeshParams{}.rimls.h * r.delta;
  const double floor = sampling_chamfer(gt::check_mesh(gtm.mesh).area, n);
  const double cd = mesh_chamfer(r.mesh, shape, n);
  EXPECT_LT(cd, 1.3 * floor + 0.5 * h * h * h) << shape << ": floor " << floor;
  RecordProperty("cd", std::to_string(cd));
}

INSTANTIATE_TEST_SUITE_P(Shapes, RimlsOnShape, ::testing::Values("cube", "sphere", "cylinder"));

// Noisy (0.5%) sphere with estimated normals: still one closed outward surface close to the GT.
TEST(Rimls, NoisySphereReconstruction) {
  PointCloud in = sampled("sphere", 8000, 0.005, 27);
  in.N = estimate_oriented_normals(in.P).N;  // the paper's protocol: PCA + orientation
  const RimlsMeshResult r = rimls_reconstruct(in);
  const gt::MeshReport rep = gt::check_mesh(r.mesh);
  EXPECT_TRUE(rep.closed_manifold());
  EXPECT_GT(rep.signed_volume, 0);
  // Noise sigma = 0.005 x diagonal(~1) ~ 0.005: residual after averaging ~ 50 neighbours is
  // well below sigma, so CD stays below floor + sigma^2.
  const double sigma = gt::noise_sigma(0.005, gt::make_shape("sphere").mesh.V);
  const double floor = sampling_chamfer(M_PI, 10000);
  EXPECT_LT(mesh_chamfer(r.mesh, "sphere", 10000), 1.3 * floor + sigma * sigma);
}

TEST(Rimls, FunctionSignAndGradient) {
  const PointCloud in = sampled("sphere", 4000, 0.0, 29);
  RimlsParams p;
  const RimlsFunction fn(in.P, in.N, 0.1, p);
  double f;
  Eigen::Vector3d g;
  ASSERT_TRUE(fn.eval(Eigen::Vector3d(0.55, 0, 0), f, g));
  EXPECT_GT(f, 0.03);
  EXPECT_GT(g.normalized().x(), 0.99);
  ASSERT_TRUE(fn.eval(Eigen::Vector3d(0, -0.45, 0), f, g));
  EXPECT_LT(f, -0.03);
  EXPECT_FALSE(fn.eval(Eigen::Vector3d(0, 0, 0), f, g));  // no point within h of the centre
  double dist;
  EXPECT_LT(fn.far_value(Eigen::Vector3d(0, 0, 0), dist), 0);
  EXPECT_NEAR(dist, 0.5, 0.02);
}

TEST(Rimls, Errors) {
  PointCloud no_normals = sampled("cube", 2000, 0.0, 1);
  no_normals.N.resize(0, 3);
  EXPECT_THROW(rimls_reconstruct(no_normals), InvalidInputError);
  RimlsParams use;
  use.use_input_normals = true;
  EXPECT_THROW(rimls_consolidate(no_normals, use), InvalidInputError);
  EXPECT_THROW(rimls_consolidate(sampled("cube", 10, 0.0, 1)), InvalidInputError);
  EXPECT_THROW(rimls_reconstruct(sampled("cube", 5, 0.0, 1)), InvalidInputError);
  auto bad = [](auto mutate) {
    RimlsMeshParams q;
    mutate(q);
    EXPECT_THROW(q.validate(), InvalidInputError);
  };
  bad([](RimlsMeshParams& q) { q.rimls.h = 0; });
  bad([](RimlsMeshParams& q) { q.rimls.sigma_n = -1; });
  bad([](RimlsMeshParams& q) { q.rimls.sigma_r = -0.5; });
  bad([](RimlsMeshParams& q) { q.rimls.max_refit = 0; });
  bad([](RimlsMeshParams& q) { q.rimls.max_projection_iterations = 0; });
  bad([](RimlsMeshParams& q) { q.rimls.projection_accuracy = 0; });
  bad([](RimlsMeshParams& q) { q.cell = 0; });
  bad([](RimlsMeshParams& q) { q.margin = 1; });
  bad([](RimlsMeshParams& q) { q.min_component_fraction = 1.5; });
  RimlsMeshParams tiny;
  tiny.cell = 0.001;  // a 1e-3 delta grid would need ~1e15 vertices
  EXPECT_THROW(rimls_reconstruct(sampled("cube", 2000, 0.0, 1), tiny), InvalidInputError);
  EXPECT_THROW(RimlsFunction(Points(0, 3), Points(0, 3), 0.1, RimlsParams{}), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::baselines
