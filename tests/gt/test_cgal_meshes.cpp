// Opt-in check (LABELS long) of the CGAL meshes extracted by scripts/get_cgal_meshes.sh: every
// mesh of configs/datasets/cgal_meshes.json loads and is a closed, consistently oriented,
// single-component 2-manifold. Skipped when data/cgal does not exist.
#include "gt/features.h"
#include "gt/mesh_checks.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace rfeps::gt {
namespace {

namespace fs = std::filesystem;

TEST(CgalMeshes, EveryManifestMeshIsClosed) {
  const fs::path root(RFEPS_SOURCE_DIR);
  if (!fs::is_directory(root / "data" / "cgal"))
    GTEST_SKIP() << "data/cgal is missing: run scripts/get_cgal_meshes.sh";
  const fs::path manifest = root / "configs" / "datasets" / "cgal_meshes.json";
  std::ifstream in(manifest);
  ASSERT_TRUE(in) << manifest;
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("name"), "cgal_meshes");
  ASSERT_GE(j.at("models").size(), 20u);
  for (const auto& m : j.at("models")) {
    const std::string name = m.at("name");
    const fs::path mesh = manifest.parent_path() / m.at("mesh").get<std::string>();
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::is_regular_file(mesh)) << mesh << " (re-run scripts/get_cgal_meshes.sh)";
    const GroundTruth gt = load_ground_truth(mesh.string());
    const MeshReport r = check_mesh(gt.mesh);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.nonmanifold_edges, 0u);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.nonmanifold_vertices, 0u);
    EXPECT_EQ(r.components, 1u);
    EXPECT_GT(r.signed_volume, 0.0);  // outward oriented
    EXPECT_EQ(gt.feature_source, "dihedral:30");
    std::cout << name << ": V " << gt.mesh.V.rows() << ", F " << gt.mesh.F.rows() << ", genus "
              << r.genus() << ", degenerate faces " << r.degenerate_faces << ", volume "
              << r.signed_volume << ", feature curves " << gt.features.size() << " (length "
              << gt.features.total_length() << ")\n";
  }
}

}  // namespace
}  // namespace rfeps::gt
