#include "baselines/advancing_front.h"
#include "baselines/normals.h"

#include "baselines_test_util.h"
#include "core/errors.h"
#include "core/spacing.h"
#include "gt/mesh_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <iostream>

namespace rfeps::baselines {
namespace {

using testing::mesh_chamfer;
using testing::sampled;
using testing::sampling_chamfer;

class GdOnShape : public ::testing::TestWithParam<std::string> {};

// Clean samples: the interpolating mesh is oriented outward (volume within 5% of the GT's) and
// its CD to the GT (10K samples each) is within the two-sampling floor 2A/(pi n) plus the chord
// error of triangles of edge ~delta: on the sphere (R = 0.5) the sagitta delta^2/(8R) is
// negligible; at the cube's and cylinder's edges the mesh cuts corners over a band of width
// ~delta with deviation <= delta/2, adding at most (12 delta / 6) x (delta/2)^2 x 2 = delta^3 to CD.
TEST_P(GdOnShape, CleanInputOrientedAndClose) {
  const std::string shape = GetParam();
  const PointCloud in = sampled(shape, 8000, 0.0, 31);
  const AdvancingFrontResult r = advancing_front_reconstruct(in);
  const gt::MeshReport rep = gt::check_mesh(r.mesh);
  const gt::ShapeModel gtm = gt::make_shape(shape);
  const gt::MeshReport gtr = gt::check_mesh(gtm.mesh);
  EXPECT_EQ(rep.inconsistent_edges, 0u);
  EXPECT_NEAR(rep.signed_volume, gtr.signed_volume, 0.05 * gtr.signed_volume);
  const std::size_t n = 10000;
  const double cd = mesh_chamfer(r.mesh, shape, n);
  const double spacing = average_spacing(in.P);
  EXPECT_LT(cd, 1.3 * sampling_chamfer(gtr.area, n) + spacing * spacing * spacing) << shape;
  std::cout << "[gd] " << shape << ": closed " << (rep.boundary_edges == 0) << ", boundary edges "
            << rep.boundary_edges << ", nonmanifold edges " << rep.nonmanifold_edges
            << ", components " << rep.components << ", CD " << cd << "\n";
  RecordProperty("closed", rep.boundary_edges == 0 ? "yes" : "no");
}

INSTANTIATE_TEST_SUITE_P(Shapes, GdOnShape, ::testing::Values("cube", "sphere", "cylinder"));

// 0.5% noise with estimated normals (PCA + MST): the noise-sensitive interpolant has holes, so
// its signed volume means little; instead most of its projected area must face the same way as
// the exact normals. The interpolant folds back and forth over the noise, and a consistently
// oriented fold faces backwards: measured 12.5% of the projected area here, with estimated and
// with exact normals alike. A flipped patch would drop the fraction towards 0.13, so >= 0.75.
TEST(Gd, NoisyInputOrientedOutward) {
  PointCloud in = sampled("sphere", 6000, 0.005, 33);
  const Points gt_normals = in.N;
  in.N = estimate_oriented_normals(in.P).N;
  const AdvancingFrontResult r = advancing_front_reconstruct(in);
  const gt::MeshReport rep = gt::check_mesh(r.mesh);
  EXPECT_GT(r.mesh.F.rows(), 6000);
  EXPECT_GE(testing::oriented_area_fraction(r.mesh, gt_normals), 0.75);
  std::cout << "[gd] noisy sphere: boundary edges " << rep.boundary_edges << ", components "
            << rep.components << "\n";
}

// Reversing the input normals reverses the output: orientation follows the normals.
TEST(Gd, OrientationFollowsNormals) {
  PointCloud in = sampled("cube", 3000, 0.0, 35);
  const double v_out = gt::check_mesh(advancing_front_reconstruct(in).mesh).signed_volume;
  in.N = -in.N;
  const double v_in = gt::check_mesh(advancing_front_reconstruct(in).mesh).signed_volume;
  EXPECT_GT(v_out, 0.9);
  EXPECT_NEAR(v_in, -v_out, 1e-12);
}

// orient = false (the failure gate's reference): no normals needed, and the same triangles as the
// oriented run (as sets of vertices; CGAL's facet order follows its handle addresses, which
// differ between two runs in one process).
TEST(Gd, UnorientedNeedsNoNormalsAndKeepsTheFaces) {
  PointCloud in = sampled("cube", 3000, 0.0, 35);
  in.N = -in.N;  // inward normals: the oriented run reverses CGAL's outward facets
  const AdvancingFrontResult oriented = advancing_front_reconstruct(in);
  PointCloud bare;
  bare.P = in.P;
  AdvancingFrontParams p;
  p.orient = false;
  const AdvancingFrontResult plain = advancing_front_reconstruct(bare, p);
  EXPECT_EQ(plain.patches, 0u);
  EXPECT_EQ(plain.flipped_faces, 0u);
  EXPECT_EQ(oriented.flipped_faces, static_cast<std::size_t>(oriented.mesh.F.rows()));
  EXPECT_GT(gt::check_mesh(plain.mesh).signed_volume, 0.9);
  const auto triangles = [](const Faces& F) {
    std::vector<std::array<int, 3>> t(static_cast<std::size_t>(F.rows()));
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      t[static_cast<std::size_t>(f)] = {F(f, 0), F(f, 1), F(f, 2)};
      std::sort(t[static_cast<std::size_t>(f)].begin(), t[static_cast<std::size_t>(f)].end());
    }
    std::sort(t.begin(), t.end());
    return t;
  };
  ASSERT_EQ(plain.mesh.F.rows(), oriented.mesh.F.rows());
  EXPECT_TRUE(triangles(plain.mesh.F) == triangles(oriented.mesh.F));
}

TEST(Gd, Errors) {
  PointCloud no_normals = sampled("cube", 500, 0.0, 1);
  no_normals.N.resize(0, 3);
  EXPECT_THROW(advancing_front_reconstruct(no_normals), InvalidInputError);
  EXPECT_THROW(advancing_front_reconstruct(sampled("cube", 3, 0.0, 1)), InvalidInputError);
  AdvancingFrontParams p;
  p.beta = 0;
  EXPECT_THROW(p.validate(), InvalidInputError);
  p = AdvancingFrontParams{};
  p.radius_ratio_bound = -1;
  EXPECT_THROW(p.validate(), InvalidInputError);
}

}  // namespace
}  // namespace rfeps::baselines
