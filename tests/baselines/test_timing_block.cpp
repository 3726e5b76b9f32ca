// Wall time of each baseline on 50K samples of the built-in block (opt-in: LABELS long).
// Prints one line per method; asserts only that every method produced a plausible output.
#include "baselines/advancing_front.h"
#include "baselines/ear.h"
#include "baselines/normals.h"
#include "baselines/rimls.h"

#include "baselines_test_util.h"
#include "gt/mesh_checks.h"

#include <gtest/gtest.h>

#include <iostream>

namespace rfeps::baselines {
namespace {

void report(const std::string& name, double seconds, const std::string& extra) {
  std::cout << "[timing] block 50K " << name << ": " << seconds << " s" << extra << "\n";
}

std::string mesh_info(const TriangleMesh& m) {
  const gt::MeshReport r = gt::check_mesh(m);
  return ", " + std::to_string(m.F.rows()) + " faces, closed manifold " +
         (r.closed_manifold() ? "yes" : "no") + ", boundary edges " +
         std::to_string(r.boundary_edges) + ", nonmanifold edges " +
         std::to_string(r.nonmanifold_edges) + ", components " + std::to_string(r.components) +
         ", volume " + std::to_string(r.signed_volume);
}

class Block50K : public ::testing::TestWithParam<double> {};

TEST_P(Block50K, AllMethods) {
  const double level = GetParam();
  const PointCloud in = testing::sampled("block", 50000, level, 51);
  std::cout << "[timing] noise level " << level << "\n";
  const NormalResult nr = estimate_oriented_normals(in.P);
  report("normals (pca+mst)", nr.seconds, "");
  PointCloud oriented = in;
  oriented.N = nr.N;

  const EarResult ear = ear_consolidate(in);
  report("ear", ear.seconds, ", " + std::to_string(ear.cloud.size()) + " points");
  EXPECT_EQ(ear.cloud.size(), 200000);

  const RimlsConsolidationResult rc = rimls_consolidate(in);
  report("rimls consolidation", rc.seconds, ", failed " + std::to_string(rc.failed));

  const RimlsMeshResult rm = rimls_reconstruct(oriented);
  report("rimls reconstruction", rm.seconds, mesh_info(rm.mesh));
  EXPECT_GT(gt::check_mesh(rm.mesh).signed_volume, 0);

  const AdvancingFrontResult gd = advancing_front_reconstruct(oriented);
  const double agree = testing::oriented_area_fraction(gd.mesh, in.N);  // vs exact normals
  report("gd", gd.seconds, mesh_info(gd.mesh) + ", area facing like the GT normals " +
                               std::to_string(agree));
  // Clean: the output faces outward. Noisy (sigma ~ 0.75 delta here) the interpolant crumples;
  // the same measure with the exact normals driving the orientation tells whether the
  // estimated normals or the folding are to blame.
  if (level == 0) {
    EXPECT_GE(agree, 0.99);
  } else {
    const AdvancingFrontResult gd_gt = advancing_front_reconstruct(in);
    std::cout << "[timing] gd oriented by the exact normals: area facing like the GT normals "
              << testing::oriented_area_fraction(gd_gt.mesh, in.N) << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Noise, Block50K, ::testing::Values(0.0, 0.005));

}  // namespace
}  // namespace rfeps::baselines
