// The experiment configs and manifests shipped in configs/ parse, and expand to the documented
// number of cases.
#include "batch/cases.h"
#include "batch/experiment.h"
#include "batch/manifest.h"
#include "config/consolidation_json.h"
#include "config/pipeline_config.h"
#include "core/errors.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

namespace rfeps::batch {
namespace {

const std::string kConfigs = std::string(RFEPS_SOURCE_DIR) + "/configs/";

std::size_t sets_times_robustness(const Experiment& x) {
  return x.parameter_sets.size() * std::max<std::size_t>(1, x.robustness.size());
}

TEST(ShippedConfigs, ExperimentsParseAndExpand) {
  const Manifest smoke = load_manifest(kConfigs + "datasets/smoke.json");
  ASSERT_EQ(smoke.models.size(), 2u);
  // A dataset of 10 built-in shapes (configs/datasets/builtin.json of the gt module has the same).
  const Manifest builtin = parse_manifest(nlohmann::json::parse(R"({"models": [
      {"name": "cube", "shape": "cube"}, {"name": "block", "shape": "block"}, {"name": "lbracket", "shape": "lbracket"},
      {"name": "cylinder", "shape": "cylinder"}, {"name": "sphere", "shape": "sphere"}, {"name": "w30", "shape": "wedge30"},
      {"name": "w60", "shape": "wedge60"}, {"name": "w90", "shape": "wedge90"}, {"name": "w120", "shape": "wedge120"},
      {"name": "w150", "shape": "wedge150"}]})"), "builtin", ".");
  ASSERT_EQ(builtin.models.size(), 10u);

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

  const Experiment rvd = load_experiment(kConfigs + "experiments/rpd_vs_rvd.json");
  ASSERT_EQ(rvd.methods.size(), 2u);
  EXPECT_EQ(expand_cases(smoke, rvd).size(), 2u * 4u * 2u);
  const Experiment depth = load_experiment(kConfigs + "experiments/spr_depth.json");
  EXPECT_EQ(expand_cases(smoke, depth).size(), 2u * 2u * 4u);  // automatic + depth 6, 7, 8

  const Experiment parity = load_experiment(kConfigs + "experiments/orientation_parity.json");
  ASSERT_EQ(parity.parameter_sets.size(), 3u);  // the implicit default set first
  EXPECT_EQ(parity.parameter_sets[1].name, "no_parity");
  EXPECT_EQ(parity.parameter_sets[1].patch,
            path_patch(resolve_parameter_path("consolidation.denoise.patch_orientation.parity.enabled"), false));
  EXPECT_EQ(parity.parameter_sets[2].name, "no_thin_sheets");
  EXPECT_EQ(parity.parameter_sets[2].patch,
            path_patch(resolve_parameter_path("consolidation.denoise.patch_orientation.parity.thin_sheets"), false));
  EXPECT_EQ(expand_cases(smoke, parity).size(), 2u * 4u * 3u);  // default + no_parity + no_thin_sheets

  const Experiment rob = load_experiment(kConfigs + "experiments/robustness.json");
  ASSERT_EQ(rob.methods.size(), 2u);
  EXPECT_EQ(rob.methods[1].consolidation, "none");  // the failure gate's reference, none+gd
  EXPECT_EQ(rob.methods[1].reconstruction, "gd");
  EXPECT_EQ(expand_cases(smoke, rob).size(), 2u * 4u * 2u);

  const Experiment sm = load_experiment(kConfigs + "experiments/smoke.json");
  EXPECT_EQ(sm.n_points, 10000u);
  const std::vector<Case> cases = expand_cases(smoke, sm);
  ASSERT_EQ(cases.size(), 4u);
  EXPECT_EQ(cases[1].id, "cube/noise0.005/seed1/default/rfeps+rpd");
}

TEST(ShippedConfigs, PipelineConfigsParseToTheirStatedValues) {
  const config::PipelineConfig paper = config::read_pipeline_config(kConfigs + "paper_defaults.json");
  EXPECT_EQ(paper.consolidation.denoise.xi, pipeline::DenoiseParams().xi);
  // paper_defaults.json lists the code's defaults of every consolidation key.
  EXPECT_EQ(config::consolidation_to_json(paper.consolidation),
            config::consolidation_to_json(pipeline::ConsolidationParams()));
  const config::PipelineConfig fixed = config::read_pipeline_config(kConfigs + "fixed_radius.json");
  EXPECT_EQ(fixed.consolidation.neighbourhood.radius, 2.0);
  EXPECT_EQ(fixed.consolidation.neighbourhood.noisy_radius, 0.0);
  EXPECT_EQ(fixed.consolidation.denoise.xi, pipeline::DenoiseParams().xi);
  const config::PipelineConfig step1 = config::read_pipeline_config(kConfigs + "paper_step1.json");
  EXPECT_EQ(step1.consolidation.denoise.xi, 0.1);
  EXPECT_EQ(step1.consolidation.denoise.max_iterations, 10);
  EXPECT_EQ(step1.consolidation.denoise.filter_angle_deg, 0.0);
  EXPECT_EQ(step1.consolidation.denoise.orientation, pipeline::NormalOrientation::Mst);
  EXPECT_EQ(step1.consolidation.denoise.max_offset_noise, 0.0);
}

TEST(ShippedConfigs, DevelopmentHalvesAreDisjointAndCoverTheDevelopmentModels) {
  // The manifests name files outside a user's clone (../shared/data/abc-dev, data/cgal): read
  // them as JSON, not through load_manifest, which checks that every file exists.
  std::map<std::string, int> seen;
  for (const char* half : {"dev_tuning", "dev_validation"}) {
    std::ifstream f(kConfigs + "datasets/" + half + ".json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["models"].size(), 20u) << half;
    for (const auto& m : j["models"]) ++seen[m["name"].get<std::string>()];
  }
  EXPECT_EQ(seen.size(), 40u);
  for (const auto& [name, n] : seen) EXPECT_EQ(n, 1) << name << " is in both halves";
  for (const char* m : {"cube", "block", "fandisk", "rotor", "abc1", "abc9", "turbine", "wedge150"}) EXPECT_EQ(seen.count(m), 1u) << m;
}

TEST(ShippedConfigs, CgalManifestNeedsTheExtractedMeshes) {
  // data/cgal/ is filled by scripts/get_cgal_meshes.sh (git-ignored): check both outcomes.
  for (const char* name : {"datasets/cgal4.json"}) {
    bool all = true;
    for (const char* m : {"fandisk", "anchor", "part", "rotor"})
      all = all && std::filesystem::exists(kConfigs + "../data/cgal/" + m + ".off");
    if (all) {
      const Manifest m = load_manifest(kConfigs + name);
      ASSERT_EQ(m.models.size(), 4u);
      EXPECT_EQ(m.models[0].name, "fandisk");
      EXPECT_EQ(m.models[0].kind, ModelSpec::Kind::Mesh);
      EXPECT_EQ(m.models[0].file_hash.size(), 16u);
    } else {
      try {
        load_manifest(kConfigs + name);
        ADD_FAILURE() << "expected a missing-file error";
      } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find(": file '../../data/cgal/"), std::string::npos)
            << e.what();
      }
    }
  }
}


TEST(ShippedConfigs, ComparisonBaselinesAreTheFirst12CasesOfTheFullComparison) {
  // comparison_baselines.json runs first; comparison.json later adds the 5 rfeps combinations
  // and the 3 external tools (configs/external/) into the same folder: the shared cases must have
  // the same ids, hashes and axis order.
  const Manifest smoke = load_manifest(kConfigs + "datasets/smoke.json");
  const Experiment full = load_experiment(kConfigs + "experiments/comparison.json");
  const Experiment base = load_experiment(kConfigs + "experiments/comparison_baselines.json");
  ASSERT_EQ(full.methods.size(), 20u);
  ASSERT_EQ(base.methods.size(), 12u);
  EXPECT_EQ(full.name, base.name);
  EXPECT_EQ(full.n_points, 50000u);
  EXPECT_EQ(full.noise_levels, (std::vector<double>{0, 0.0025, 0.005, 0.01}));
  std::size_t rfeps = 0;
  for (const Method& m : full.methods) rfeps += m.consolidation == "rfeps" ? 1 : 0;
  EXPECT_EQ(rfeps, 5u);
  std::vector<std::string> external;
  for (const Method& m : full.methods)
    if (m.external_reconstruction()) {
      external.push_back(m.id());
      // The filter scripts and the Python file are hashed into the case.
      EXPECT_FALSE(m.external_files.empty()) << m.id();
      EXPECT_EQ(m.reconstruction_external["needs_normals"], true) << m.id();
    }
  EXPECT_EQ(external, (std::vector<std::string>{"none+meshlab-spr", "none+meshlab-bpa", "none+open3d-bpa"}));
  for (const Method& m : base.methods) {
    EXPECT_NE(m.consolidation, "rfeps");
    EXPECT_NE(m.reconstruction, "rpd");  // no edge points: RPD = RVD
  }
  const std::vector<Case> all = expand_cases(smoke, full);
  const std::vector<Case> some = expand_cases(smoke, base);
  EXPECT_EQ(all.size(), 2u * 4u * 20u);
  std::map<std::string, const Case*> by_id;
  for (const Case& c : all) by_id[c.id] = &c;
  for (const Case& c : some) {
    ASSERT_EQ(by_id.count(c.id), 1u) << c.id;
    EXPECT_EQ(by_id[c.id]->hash, c.hash) << c.id;
    EXPECT_EQ(by_id[c.id]->order, c.order) << c.id;
  }
  // select_methods keeps ids, hashes and order: "rfeps" selects the 5 rfeps combinations.
  const std::vector<Case> mine = select_methods(all, {"rfeps", "none+gd"});
  EXPECT_EQ(mine.size(), 2u * 4u * 6u);
  for (const Case& c : mine) {
    EXPECT_TRUE(c.method.consolidation == "rfeps" || c.method.id() == "none+gd") << c.id;
    EXPECT_EQ(by_id[c.id]->hash, c.hash);
    EXPECT_EQ(by_id[c.id]->order, c.order);
  }
  try {
    select_methods(all, {"rfeps+rpd", "ours"});
    ADD_FAILURE() << "expected an error for a method that selects nothing";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("'ours' selects no case"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rfeps::batch
