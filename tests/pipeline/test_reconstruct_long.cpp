// Long reconstruction runs (ctest -L long): the 50K clean cube.
#include "pipeline/reconstruct.h"
#include "recon_fixtures.h"

#include <gtest/gtest.h>

using namespace rfeps;
using namespace rfeps::pipeline;

TEST(ReconstructLong, CleanCube50K) {
  const PointCloud c = test::cube_cloud(50000, 21);
  const ReconstructionResult r = reconstruct(c, ReconstructionParams{});
  EXPECT_TRUE(r.valid) << "boundary " << r.check.boundary_edges << " nm-edges " << r.check.nonmanifold_edges
                       << " nm-vertices " << r.check.nonmanifold_vertices << " inconsistent "
                       << r.check.inconsistent_edges << " degenerate " << r.check.degenerate_faces << " dup "
                       << r.check.duplicate_faces << " volume " << r.check.volume << " | repair changes "
                       << r.repair.changes() << " holes " << r.repair.holes_filled << " unfilled "
                       << r.repair.holes_unfilled << " rounds " << r.repair.rounds << " degenerate removed "
                       << r.repair.degenerate_faces_removed << " multi-hit " << r.dual_stats.multi_hit_facets
                       << " unoriented " << r.dual_stats.unoriented_facets;
  EXPECT_EQ(r.check.genus, 0);
  EXPECT_EQ(r.check.components, 1);
  EXPECT_EQ(test::straddling_faces(r.mesh), 0);
  EXPECT_NEAR(r.features.total_length(), 12.0, 1e-9);
  ReconstructionParams rvd;
  rvd.power.edge_weight = 0;
  const ReconstructionResult v = reconstruct(c, rvd);
  EXPECT_TRUE(v.valid);
  EXPECT_GT(test::straddling_faces(v.mesh), 20 * std::max(1, test::straddling_faces(r.mesh)));
}
