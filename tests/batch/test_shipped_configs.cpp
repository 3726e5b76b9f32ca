// The experiment configs and manifests shipped in configs/ parse, and expand to the documented
// number of cases.
#include "batch/cases.h"
#include "batch/experiment.h"
#include "batch/manifest.h"
#include "core/errors.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rfeps::batch {
namespace {

const std::string kConfigs = std::string(RFEPS_SOURCE_DIR) + "/configs/";

std::size_t sets_times_robustness(const Experiment& x) {
  return x.parameter_sets.size() * std::max<std::size_t>(1, x.robustness.size());
}

TEST(ShippedConfigs, ExperimentsParseAndExpand) {
  const Manifest smoke = load_manifest(kConfigs + "datasets/smoke.json");
  ASSERT_EQ(smoke.models.size(), 2u);
  const Manifest builtin = load_manifest(kConfigs + "datasets/builtin.json");
  EXPECT_EQ(builtin.models.size(), 10u);

  const Experiment paper = load_experiment(kConfigs + "experiments/paper_defaults.json");
  EXPECT_EQ(paper.n_points, 50000u);
  EXPECT_EQ(paper.noise_levels, (std::vector<double>{0, 0.0025, 0.005, 0.01}));
  EXPECT_EQ(expand_cases(builtin, paper).size(), 10u * 4u);

  const Experiment ablation = load_experiment(kConfigs + "experiments/ablation.json");
  EXPECT_EQ(ablation.parameter_sets.size(), 1u + 4u + 3u + 3u);
  EXPECT_EQ(ablation.parameter_sets[2].name, "xi=0.1");
  EXPECT_EQ(ablation.parameter_sets[5].name, "r=1.5");
  EXPECT_EQ(ablation.parameter_sets[10].name, "mu=0.001");
  EXPECT_EQ(expand_cases(smoke, ablation).size(), 2u * 2u * 11u);

  const Experiment kmeans = load_experiment(kConfigs + "experiments/kmeans_vs_ot.json");
  ASSERT_EQ(kmeans.parameter_sets.size(), 2u);
  EXPECT_EQ(kmeans.parameter_sets[1].patch, path_patch(resolve_parameter_path("edge_zone_solver"), "kmeans"));

  const Experiment robust = load_experiment(kConfigs + "experiments/normal_robustness.json");
  ASSERT_EQ(robust.robustness.size(), 7u);
  EXPECT_EQ(robust.robustness[1].name, "flip=0.05");
  EXPECT_EQ(robust.robustness[6].name, "tau=0.2");
  EXPECT_EQ(sets_times_robustness(robust), 7u);

  const Experiment noise = load_experiment(kConfigs + "experiments/noise_sweep.json");
  EXPECT_EQ(expand_cases(smoke, noise).size(), 2u * 8u * 4u);

  const Experiment sm = load_experiment(kConfigs + "experiments/smoke.json");
  EXPECT_EQ(sm.n_points, 5000u);
  const std::vector<Case> cases = expand_cases(smoke, sm);
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[1].id, "cube/noise0.005/seed1/default/rfeps+rpd");
}

TEST(ShippedConfigs, CgalManifestsNeedTheExtractedMeshes) {
  for (const char* name : {"datasets/cgal.json", "datasets/cgal4.json"}) {
    const std::string probe = kConfigs + "../data/cgal/meshes/fandisk.off";
    if (std::filesystem::exists(probe)) {
      const Manifest m = load_manifest(kConfigs + name);
      EXPECT_EQ(m.models.size(), std::string(name) == "datasets/cgal.json" ? 22u : 4u);
      EXPECT_EQ(m.models[0].kind, ModelSpec::Kind::Mesh);
    } else {
      try {
        load_manifest(kConfigs + name);
        ADD_FAILURE() << "expected a missing-file error";
      } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find("models[0].mesh: file '../../data/cgal/meshes/"), std::string::npos)
            << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace rfeps::batch
