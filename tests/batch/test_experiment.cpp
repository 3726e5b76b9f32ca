#include "batch/cases.h"
#include "batch/experiment.h"
#include "batch/hash.h"
#include "batch/parameter_paths.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <set>

namespace rfeps::batch {
namespace {

using nlohmann::json;
using test::expect_error;

Experiment parse(const std::string& text) { return parse_experiment(json::parse(text), "configs/e.json"); }

std::string path_of(const std::string& name) { return resolve_parameter_path(name); }

TEST(Experiment, DefaultsArePaperDefaults) {
  const Experiment x = parse("{}");
  EXPECT_EQ(x.name, "e");
  EXPECT_EQ(x.n_points, 50000u);
  EXPECT_EQ(x.noise_levels, (std::vector<double>{0, 0.0025, 0.005, 0.01}));
  EXPECT_EQ(x.seeds, (std::vector<std::uint64_t>{1}));
  ASSERT_EQ(x.parameter_sets.size(), 1u);
  EXPECT_EQ(x.parameter_sets[0].name, "default");
  EXPECT_TRUE(x.parameter_sets[0].patch.empty());
  ASSERT_EQ(x.methods.size(), 1u);
  EXPECT_EQ(x.methods[0].id(), "rfeps+rpd");
  EXPECT_TRUE(x.robustness.empty());
  EXPECT_TRUE(x.evaluation.is_object() && x.evaluation.empty());
}

TEST(Experiment, SweepsSetsAndPatches) {
  const Experiment x = parse(R"({
    "n_points": 5000, "noise_levels": [0, 0.005], "seeds": [1, 2],
    "parameter_sets": [
      {"name": "xi", "sweep": {"param": "xi", "values": [1, 0.1, 0.01, 0.001]}},
      {"name": "r", "sweep": {"path": "consolidation.radius", "values": [1.5, 2, 3]}},
      {"name": "kmeans", "set": {"edge_zone_solver": "kmeans"}},
      {"name": "both", "set": {"xi": 0.5, "consolidation.radius": 3}},
      {"name": "spr8", "config": {"reconstruction": {"spr": {"depth": 8}}}}],
    "methods": [{"consolidation": "rfeps", "reconstruction": "rpd"}, {"reconstruction": "rvd"},
                {"consolidation": "none", "reconstruction": "spr"}],
    "robustness": [{"name": "flip", "sweep": {"param": "normal_flip_fraction", "values": [0.05, 0.1, 0.2]}}],
    "evaluation": {"n_samples": 100000, "mode": "samples"}})");
  EXPECT_EQ(x.n_points, 5000u);
  std::vector<std::string> names;
  for (const auto& s : x.parameter_sets) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"default", "xi=1", "xi=0.1", "xi=0.01", "xi=0.001", "r=1.5", "r=2",
                                             "r=3", "kmeans", "both", "spr8"}));
  EXPECT_EQ(x.parameter_sets[2].patch, json::parse(R"({"consolidation": {"denoise": {"xi": 0.1}}})"));
  EXPECT_EQ(x.parameter_sets[5].patch, json::parse(R"({"consolidation": {"radius": 1.5}})"));
  EXPECT_EQ(x.parameter_sets[8].patch, path_patch(path_of("edge_zone_solver"), "kmeans"));
  EXPECT_EQ(x.parameter_sets[9].patch, json::parse(R"({"consolidation": {"denoise": {"xi": 0.5}, "radius": 3}})"));
  EXPECT_EQ(x.parameter_sets[10].patch, json::parse(R"({"reconstruction": {"spr": {"depth": 8}}})"));
  ASSERT_EQ(x.methods.size(), 3u);
  EXPECT_EQ(x.methods[1].id(), "rfeps+rvd");
  EXPECT_EQ(x.methods[2].id(), "none+spr");
  ASSERT_EQ(x.robustness.size(), 4u);
  EXPECT_EQ(x.robustness[0].name, "none");
  EXPECT_EQ(x.robustness[3].name, "flip=0.2");
  EXPECT_EQ(x.evaluation["n_samples"], 100000);
}

TEST(Experiment, ParameterTableIsConsistent) {
  std::set<std::string> names;
  for (const auto& [name, path] : parameter_paths()) {
    EXPECT_TRUE(names.insert(name).second) << name;
    EXPECT_EQ(name.find('.'), std::string::npos) << name;
    EXPECT_TRUE(path.rfind("consolidation.", 0) == 0 || path.rfind("reconstruction.", 0) == 0) << path;
    EXPECT_EQ(resolve_parameter_path(name), path);
  }
  EXPECT_EQ(resolve_parameter_path("a.b"), "a.b");
  EXPECT_THROW(resolve_parameter_path("nosuch"), InvalidInputError);
}

TEST(Experiment, MergePatchIsRfc7386) {
  // RFC 7386 appendix A examples.
  EXPECT_EQ(merge_patch(json::parse(R"({"a":"b"})"), json::parse(R"({"a":"c"})")), json::parse(R"({"a":"c"})"));
  EXPECT_EQ(merge_patch(json::parse(R"({"a":"b"})"), json::parse(R"({"b":"c"})")), json::parse(R"({"a":"b","b":"c"})"));
  EXPECT_EQ(merge_patch(json::parse(R"({"a":"b"})"), json::parse(R"({"a":null})")), json::parse(R"({})"));
  EXPECT_EQ(merge_patch(json::parse(R"({"a":{"b":"c"}})"), json::parse(R"({"a":{"b":"d","c":null}})")),
            json::parse(R"({"a":{"b":"d"}})"));
  EXPECT_EQ(merge_patch(json::parse(R"({"a":[{"b":"c"}]})"), json::parse(R"({"a":[1]})")), json::parse(R"({"a":[1]})"));
  EXPECT_EQ(merge_patch(json::parse(R"({"e":null})"), json::parse(R"({"a":1})")), json::parse(R"({"e":null,"a":1})"));
  EXPECT_EQ(merge_patch(json::parse(R"([1,2])"), json::parse(R"({"a":"b","c":null})")), json::parse(R"({"a":"b"})"));
  EXPECT_EQ(path_patch("a.b.c", 1), json::parse(R"({"a":{"b":{"c":1}}})"));
  EXPECT_EQ(path_patch("a", "x"), json::parse(R"({"a":"x"})"));
}

TEST(Experiment, EveryErrorNamesFileAndKeyPath) {
  const std::string f = "configs/e.json: ";
  expect_error([] { parse(R"({"n_point": 5})"); }, {f + "n_point: unknown key"});
  expect_error([] { parse(R"({"n_points": "many"})"); }, {f + "n_points: expected a non-negative integer, got a string"});
  expect_error([] { parse(R"({"n_points": 2.5})"); }, {f + "n_points: expected a non-negative integer, got 2.5"});
  expect_error([] { parse(R"({"n_points": -3})"); }, {f + "n_points: expected a non-negative integer, got -3"});
  expect_error([] { parse(R"({"n_points": 0})"); }, {f + "n_points: must be at least 1"});
  expect_error([] { parse(R"({"noise_levels": []})"); }, {f + "noise_levels: empty list"});
  expect_error([] { parse(R"({"noise_levels": 0.1})"); }, {f + "noise_levels: expected an array, got a number"});
  expect_error([] { parse(R"({"noise_levels": [0, "x"]})"); }, {f + "noise_levels[1]: expected a number, got a string"});
  expect_error([] { parse(R"({"noise_levels": [0, 1.5]})"); }, {f + "noise_levels[1]: noise level must be in [0, 1)"});
  expect_error([] { parse(R"({"noise_levels": [0.1, 0.1]})"); }, {f + "noise_levels[1]: duplicate noise level"});
  expect_error([] { parse(R"({"seeds": []})"); }, {f + "seeds: empty list"});
  expect_error([] { parse(R"({"seeds": [1, true]})"); }, {f + "seeds[1]: expected a non-negative integer, got a boolean"});
  expect_error([] { parse(R"({"seeds": [3, 3]})"); }, {f + "seeds[1]: duplicate seed 3"});
  expect_error([] { parse(R"({"methods": []})"); }, {f + "methods: empty list"});
  expect_error([] { parse(R"({"methods": [{"consolidation": 1}]})"); },
               {f + "methods[0].consolidation: expected a string, got a number"});
  expect_error([] { parse(R"({"methods": [{"recon": "rpd"}]})"); }, {f + "methods[0].recon: unknown key"});
  expect_error([] { parse(R"({"methods": [{}, {"consolidation": "rfeps"}]})"); },
               {f + "methods[1]: duplicate method 'rfeps+rpd'"});
  expect_error([] { parse(R"({"methods": [{"reconstruction": "r/d"}]})"); },
               {f + "methods[0].reconstruction: 'r/d' is not usable as a folder name"});
  expect_error([] { parse(R"({"parameter_sets": []})"); }, {f + "parameter_sets: empty list"});
  expect_error([] { parse(R"({"parameter_sets": [{"config": {}}]})"); }, {f + "parameter_sets[0]: missing key 'name'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "cfg": {}}]})"); }, {f + "parameter_sets[0].cfg: unknown key"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "config": {"evaluation": {}}}]})"); },
               {f + "parameter_sets[0].config.evaluation: unknown key"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "config": {"consolidation": 3}}]})"); },
               {f + "parameter_sets[0].config.consolidation: expected an object, got a number"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "config": {}, "set": {"xi": 1}}]})"); },
               {f + "parameter_sets[0]: give only one of 'config', 'set', 'sweep'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "set": {}}]})"); },
               {f + "parameter_sets[0].set: empty object"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "set": {"zeta": 1}}]})"); },
               {f + "parameter_sets[0].set.zeta: unknown parameter name 'zeta'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "set": {"pipeline.x": 1}}]})"); },
               {f + "parameter_sets[0].set.pipeline.x: 'pipeline.x' must start with 'consolidation.' or 'reconstruction.'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"param": "xi", "values": []}}]})"); },
               {f + "parameter_sets[0].sweep.values: empty list"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"param": "xi"}}]})"); },
               {f + "parameter_sets[0].sweep: missing key 'values'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"values": [1]}}]})"); },
               {f + "parameter_sets[0].sweep: needs exactly one of 'param'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"path": "consolidation..xi", "values": [1]}}]})"); },
               {f + "parameter_sets[0].sweep.path: 'consolidation..xi' has an empty key component"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"path": "consolidation", "values": [1]}}]})"); },
               {f + "parameter_sets[0].sweep.path: 'consolidation' names a whole section"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"param": "xi", "values": [1, [2]]}}]})"); },
               {f + "parameter_sets[0].sweep.values[1]: sweep values must be numbers, strings or booleans, got an array"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "xi", "sweep": {"param": "xi", "values": [0.1, 0.10]}}]})"); },
               {f + "parameter_sets[0].sweep.values[1]: duplicate name 'xi=0.1'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "a", "set": {"xi": 1}}, {"name": "a", "set": {"mu": 1}}]})"); },
               {f + "parameter_sets[1].name: duplicate name 'a'"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "default", "set": {"xi": 1}}]})"); },
               {f + "parameter_sets[0].name: 'default' is the reference and must have an empty patch"});
  expect_error([] { parse(R"({"parameter_sets": [{"name": "x y", "set": {"xi": 1}}]})"); },
               {f + "parameter_sets[0].name: 'x y' is not usable as a folder name"});
  expect_error([] { parse(R"({"robustness": []})"); }, {f + "robustness: empty list"});
  expect_error([] { parse(R"({"robustness": [{"name": "none", "set": {"normal_flip_fraction": 0.1}}]})"); },
               {f + "robustness[0].name: 'none' is the reference"});
  expect_error([] { parse(R"({"evaluation": [1]})"); }, {f + "evaluation: expected an object, got an array"});
  expect_error([] { parse(R"({"base_config": {"consolidation": {}, "x": {}}})"); }, {f + "base_config.x: unknown key"});
  expect_error([] { parse(R"({"name": ""})"); }, {f + "name: must not be empty"});
  expect_error([] { parse_experiment(json::parse("3"), "configs/e.json"); }, {"configs/e.json: expected an object, got a number"});
  // An explicit "default" with an empty patch is accepted and not duplicated.
  const Experiment x = parse(R"({"parameter_sets": [{"name": "default"}, {"name": "a", "set": {"xi": 1}}]})");
  ASSERT_EQ(x.parameter_sets.size(), 2u);
  EXPECT_EQ(x.parameter_sets[0].name, "default");
  EXPECT_EQ(x.parameter_sets[1].name, "a");
}

// ---------------------------------------------------------------------------------------------
// Expansion and hashes

class Expansion : public ::testing::Test {
 protected:
  void SetUp() override {
    test::write_file(dir / "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    test::write_file(dir / "a.yml", "curves: []\n");
  }
  Manifest manifest() const {
    return parse_manifest(json::parse(R"({"name": "ds", "models": [
        {"name": "a", "mesh": "a.off", "features": "a.yml"}, {"name": "cube", "shape": "cube"},
        {"name": "wedge", "shape": "wedge90"}]})"),
                          "m.json", dir.str());
  }
  test::TempDir dir;
};

TEST_F(Expansion, CountOrderAndIds) {
  const Experiment x = parse(R"({"noise_levels": [0, 0.0025, 0.005, 0.01], "seeds": [1, 7],
      "parameter_sets": [{"name": "xi", "sweep": {"param": "xi", "values": [1, 0.1, 0.01, 0.001]}}],
      "methods": [{"reconstruction": "rpd"}, {"reconstruction": "rvd"}]})");
  const std::vector<Case> cases = expand_cases(manifest(), x);
  // 3 models x 4 noise x 2 seeds x (default + 4) sets x 2 methods
  ASSERT_EQ(cases.size(), 3u * 4u * 2u * 5u * 2u);
  EXPECT_EQ(cases[0].id, "a/noise0/seed1/default/rfeps+rpd");
  EXPECT_EQ(cases[1].id, "a/noise0/seed1/default/rfeps+rvd");
  EXPECT_EQ(cases[2].id, "a/noise0/seed1/xi=1/rfeps+rpd");
  EXPECT_EQ(cases.back().id, "wedge/noise0.01/seed7/xi=0.001/rfeps+rvd");
  std::set<std::string> ids, hashes;
  for (const auto& c : cases) {
    ids.insert(c.id);
    hashes.insert(c.hash);
    EXPECT_EQ(c.hash.size(), 16u);
    EXPECT_EQ(c.hash, hash_definition(c.definition()));
    EXPECT_EQ(c.dataset, "ds");
  }
  EXPECT_EQ(ids.size(), cases.size());
  EXPECT_EQ(hashes.size(), cases.size());
  const Case& c = cases[2];
  EXPECT_EQ(c.config, json::parse(R"({"consolidation": {"denoise": {"xi": 1}}, "reconstruction": {}, "evaluation": {}})"));
  EXPECT_EQ(c.order, json::parse(R"({"model": 0, "noise": 0, "seed": 0, "parameter_set": 1, "robustness": 0, "method": 0})"));
  EXPECT_EQ(cases[0].config, json::parse(R"({"consolidation": {}, "reconstruction": {}, "evaluation": {}})"));
}

TEST_F(Expansion, RobustnessAddsAFolderAndPatchesLayerInOrder) {
  const Experiment x = parse(R"({"noise_levels": [0.005],
      "base_config": {"consolidation": {"neighbourhood": {"radius": 2.5}, "denoise": {"xi": 0.2}}},
      "parameter_sets": [{"name": "r3", "set": {"r": 3}}],
      "robustness": [{"name": "tau", "sweep": {"param": "normal_noise_tau", "values": [5, 10, 20]}}],
      "evaluation": {"mode": "surface"}})");
  const std::vector<Case> cases = expand_cases(manifest(), x);
  ASSERT_EQ(cases.size(), 3u * 1u * 1u * 2u * 4u * 1u);
  EXPECT_EQ(cases[0].id, "a/noise0.005/seed1/default/none/rfeps+rpd");
  EXPECT_EQ(cases[7].id, "a/noise0.005/seed1/r3/tau=20/rfeps+rpd");
  json expect = json::parse(R"({"consolidation": {"neighbourhood": {"radius": 3}, "denoise": {"xi": 0.2}}, "reconstruction": {},
                                "evaluation": {"mode": "surface"}})");
  expect = merge_patch(expect, path_patch(path_of("normal_noise_tau"), 20));
  EXPECT_EQ(cases[7].config, expect);
}

TEST_F(Expansion, HashStableAndSensitiveToEveryField) {
  const std::string text = R"({"n_points": 5000, "noise_levels": [0.005], "seeds": [3],
      "parameter_sets": [{"name": "m", "set": {"mu": 0.1}}], "evaluation": {"n_samples": 1000}})";
  const Manifest m = manifest();
  const Case base = expand_cases(m, parse(text))[1];  // model a, set m
  ASSERT_EQ(base.id, "a/noise0.005/seed3/m/rfeps+rpd");
  // Stable: a second expansion, and the same config with keys in another order.
  EXPECT_EQ(expand_cases(m, parse(text))[1].hash, base.hash);
  EXPECT_EQ(expand_cases(m, parse(R"({"evaluation": {"n_samples": 1000},
      "parameter_sets": [{"set": {"mu": 0.1}, "name": "m"}], "seeds": [3], "noise_levels": [0.005], "n_points": 5000})"))[1].hash,
            base.hash);
  // The experiment and dataset names and the file paths are not part of the identity.
  Case renamed = base;
  renamed.experiment = "other";
  renamed.dataset = "other";
  renamed.model.path = "/elsewhere/a.off";
  EXPECT_EQ(hash_definition(renamed.definition()), base.hash);

  // Sensitive to every field of the definition.
  std::vector<Case> variants(11, base);
  variants[0].n_points = 5001;
  variants[1].noise = 0.0050000001;
  variants[2].seed = 4;
  variants[3].parameter_set = "m2";
  variants[4].robustness = "none";
  variants[5].method.reconstruction = "rvd";
  variants[6].method.consolidation = "none";
  variants[7].config["consolidation"]["edge_points"]["mu"] = 0.10001;
  variants[8].config["evaluation"]["n_samples"] = 1001;
  variants[9].model.file_hash = "0000000000000000";
  variants[10].model.features_hash = "0000000000000000";
  std::set<std::string> seen{base.hash};
  for (std::size_t i = 0; i < variants.size(); ++i)
    EXPECT_TRUE(seen.insert(hash_definition(variants[i].definition())).second) << "field " << i;
  EXPECT_EQ(base.definition()["format_version"], kCaseFormatVersion);
  json d = base.definition();
  d["format_version"] = kCaseFormatVersion + 1;
  EXPECT_NE(hash_definition(d), base.hash);

  // Changing a byte of the mesh file or the feature file changes the hash (through the manifest).
  test::write_file(dir / "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 2 0\n3 0 1 2\n");
  const std::string h_mesh = expand_cases(manifest(), parse(text))[1].hash;
  EXPECT_NE(h_mesh, base.hash);
  test::write_file(dir / "a.yml", "curves: [ ]\n");
  const std::string h_feat = expand_cases(manifest(), parse(text))[1].hash;
  EXPECT_NE(h_feat, h_mesh);
  EXPECT_NE(h_feat, base.hash);
  // Shape models hash their name.
  const Case cube = expand_cases(m, parse(text))[2];
  Case wedge = cube;
  wedge.model.shape = "wedge90";
  EXPECT_NE(hash_definition(wedge.definition()), cube.hash);
}

TEST_F(Expansion, ExternalMethodsAreNamedByTheirParametersAndHashTheirFiles) {
  test::write_file(dir / "cfg/tool.mlx", "<FilterScript/>\n");
  const std::string source = dir / "cfg/x.json";
  const auto experiment = [&](const std::string& command_tail) {
    return parse_experiment(json::parse(R"({"noise_levels": [0], "methods": [
        {"consolidation": "none", "reconstruction": "gd"},
        {"consolidation": "none", "reconstruction": "external", "params": {"name": "tool",
         "command": ["tool", "{in}", "{out}")" + command_tail + R"(]}}]})"),
                            source);
  };
  const Experiment x = experiment(R"(, "{config_dir}/tool.mlx")");
  ASSERT_EQ(x.methods.size(), 2u);
  const Method& gd = x.methods[0];
  const Method& ext = x.methods[1];
  // A built-in method's definition is its two names (the hashes of earlier results stand).
  EXPECT_EQ(gd.to_json(), (json{{"consolidation", "none"}, {"reconstruction", "gd"}}));
  EXPECT_EQ(ext.id(), "none+tool");
  EXPECT_TRUE(ext.external_reconstruction());
  EXPECT_FALSE(ext.external_consolidation());
  EXPECT_EQ(ext.reconstruction_external["timeout_s"], 600.0);  // defaults filled in
  ASSERT_EQ(ext.external_files.size(), 1u);
  EXPECT_TRUE(ext.external_files.contains("tool.mlx"));
  EXPECT_EQ(ext.config_dir, std::filesystem::absolute(dir / "cfg").lexically_normal().string());
  const Case base = expand_cases(manifest(), x)[1];
  ASSERT_EQ(base.id, "a/noise0/seed1/default/none+tool");
  // The command and the file's bytes enter the hash; the folder's location does not.
  EXPECT_NE(expand_cases(manifest(), experiment(R"(, "{config_dir}/tool.mlx", "-v")"))[1].hash, base.hash);
  test::write_file(dir / "cfg/tool.mlx", "<FilterScript> </FilterScript>\n");
  EXPECT_NE(expand_cases(manifest(), experiment(R"(, "{config_dir}/tool.mlx")"))[1].hash, base.hash);
  Case moved = base;
  moved.method.config_dir = "/elsewhere";
  EXPECT_EQ(hash_definition(moved.definition()), base.hash);
  // Both halves external: "params" is ambiguous.
  test::expect_error(
      [&] {
        parse_experiment(json::parse(R"({"methods": [{"consolidation": "external", "reconstruction": "external",
            "params": {"name": "t", "command": ["t", "{in}", "{out}"]}}]})"),
                         source);
      },
      {"x.json: methods[0].params: both halves are external"});
}

TEST_F(Expansion, AcquisitionVariantsAddAFolderAfterTheNoiseAndEnterTheHash) {
  const Experiment plain = parse(R"({"noise_levels": [0.005]})");
  const Experiment x = parse(R"({"noise_levels": [0.005], "acquisition": [
      {"kind": "scan", "sweep": {"param": "views", "values": [3, 12]}},
      {"name": "dirty", "kind": "scan", "views": 6, "sweep": {"param": "outliers.fraction", "values": [0.05]}},
      {"kind": "holes", "radius": 0.05}]})");
  ASSERT_EQ(x.acquisition.size(), 4u);
  EXPECT_EQ(x.acquisition[0].name, "scan.views=3");
  EXPECT_EQ(x.acquisition[1].name, "scan.views=12");
  EXPECT_EQ(x.acquisition[2].name, "dirty.outliers.fraction=0.05");
  EXPECT_EQ(x.acquisition[2].spec["outliers"]["fraction"], 0.05);
  EXPECT_EQ(x.acquisition[2].spec["views"], 6);
  EXPECT_EQ(x.acquisition[3].name, "holes");
  EXPECT_EQ(x.acquisition[3].spec["count"], 5);  // defaults filled in (hashed)
  const std::vector<Case> a = expand_cases(manifest(), x), b = expand_cases(manifest(), plain);
  ASSERT_EQ(a.size(), 4 * b.size());
  EXPECT_EQ(a[0].id, "a/noise0.005/scan.views=3/seed1/default/rfeps+rpd");
  EXPECT_EQ(b[0].id, "a/noise0.005/seed1/default/rfeps+rpd");
  // Without acquisition the definition has no such key (the hashes of earlier results stand).
  EXPECT_FALSE(b[0].definition().contains("acquisition"));
  std::set<std::string> hashes;
  for (const Case& c : a) hashes.insert(c.hash);
  for (const Case& c : b) hashes.insert(c.hash);
  EXPECT_EQ(hashes.size(), a.size() + b.size());
  // Errors name the key.
  test::expect_error([&] { parse(R"({"acquisition": {"kind": "scan", "views": -1}})"); },
                     {"configs/e.json: acquisition.views"});
  test::expect_error([&] { parse(R"({"acquisition": [{"kind": "holes"}, {"kind": "holes"}]})"); },
                     {"duplicate acquisition name 'holes'"});
  test::expect_error([&] { parse(R"({"acquisition": {"kind": "scan", "sweep": {"values": [1]}}})"); },
                     {"acquisition.sweep: missing key 'param'"});
  test::expect_error([&] { parse(R"({"acquisition": []})"); }, {"acquisition: empty list"});
}

TEST_F(Expansion, DuplicateIdsAreRejected) {
  Experiment x = parse(R"({"noise_levels": [0.1]})");
  x.noise_levels.push_back(0.1);  // bypasses the parser's duplicate check
  expect_error([&] { expand_cases(manifest(), x); }, {"two cases get the same id 'a/noise0.1/seed1/default/rfeps+rpd'"});
}

}  // namespace
}  // namespace rfeps::batch
