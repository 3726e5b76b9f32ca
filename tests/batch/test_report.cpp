#include "batch/json_check.h"
#include "batch/report.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rfeps::batch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const json kCeiling[2] = {
    json::parse(R"({"cd": 1.2e-5, "f1": 0.75, "nc": 0.99, "ecd": 1e-5, "ef1": 0.9})"),   // cube
    json::parse(R"({"cd": 1.4e-5, "f1": 0.85, "nc": 0.97, "ecd": 3e-5, "ef1": 0.8})")};  // wedge

/// A case record as the runner writes it, with the fields the report reads.
json record(int model, double noise, int seed, int set, int method, const json& metrics, bool closed_manifold,
            double wall = 1.0, const std::string& error = "") {
  const std::string models[] = {"cube", "wedge"};
  const std::string sets[] = {"default", "xi=0.01"};
  const std::string cons[] = {"rfeps", "none"}, recon[] = {"rpd", "spr"};
  const std::string id = models[model] + "/noise" + format_number(noise) + "/seed" + std::to_string(seed) + "/" +
                         sets[set] + "/" + cons[method] + "+" + recon[method];
  json r = {{"schema_version", 1},
            {"id", id},
            {"hash", "0123456789abcdef"},
            {"status", error.empty() ? "ok" : "failed"},
            {"parameters",
             {{"model", {{"name", models[model]}, {"kind", "shape"}}},
              {"noise", noise},
              {"seed", seed},
              {"parameter_set", sets[set]},
              {"robustness", ""},
              {"method", {{"consolidation", cons[method]}, {"reconstruction", recon[method]}}},
              {"order", {{"model", model}, {"noise", 0}, {"seed", 0}, {"parameter_set", set}, {"robustness", 0},
                         {"method", method}}}}},
            {"wall_time_s", wall},
            {"experiment", "abl"},
            {"dataset", "toy"}};
  if (!error.empty()) {
    r["error"] = error;
    return r;
  }
  r["metrics"] = metrics;
  r["ceiling"] = kCeiling[model];
  r["settings"] = {{"n_samples", 100000}, {"mode", "samples"}};
  r["mesh_health"] = {{"closed", closed_manifold}, {"manifold", true}, {"components", method == 1 ? 3 : 1}};
  if (!closed_manifold) r["mesh_health"]["manifold"] = false;
  return r;
}

std::vector<json> fixture() {
  std::vector<json> v;
  // rfeps+rpd, default
  v.push_back(record(0, 0, 1, 0, 0, json::parse(R"({"cd": 1e-5, "f1": 0.8, "nc": 0.9, "ecd": 2e-3, "ef1": 0.6, "ocd": 1e-5, "oecd": 2e-5})"), true));
  v.push_back(record(1, 0, 1, 0, 0, json::parse(R"({"cd": 3e-5, "f1": 0.6, "nc": 0.96, "ecd": 4e-3, "ef1": 0.8, "ocd": 3e-5, "oecd": 4e-5})"), true));
  v.push_back(record(0, 0.005, 1, 0, 0, json::parse(R"({"cd": 4e-5, "f1": 0.5, "ocd": 2e-5})"), true));
  v.push_back(record(0, 0.005, 2, 0, 0, json::parse(R"({"cd": 6e-5, "f1": 0.5, "ocd": 4e-5})"), true));
  v.push_back(record(1, 0.005, 1, 0, 0, json::parse(R"({"cd": 7e-5, "f1": 0.3, "ocd": 5e-5})"), true));
  // rfeps+rpd, xi=0.01
  v.push_back(record(0, 0, 1, 1, 0, json::parse(R"({"cd": 2e-5, "f1": 0.7, "nc": 0.9, "ecd": 3e-3, "ef1": 0.35, "ocd": 1e-5})"), true));
  v.push_back(record(1, 0, 1, 1, 0, json::parse(R"({"cd": 4e-5, "f1": 0.7, "nc": 0.96, "ecd": 3e-3, "ef1": 0.35, "ocd": 1e-5})"), false));
  v.push_back(record(0, 0.005, 1, 1, 0, json::parse(R"({"cd": 3e-5, "ocd": 2e-5})"), true));
  v.push_back(record(1, 0.005, 1, 1, 0, json{}, true, 1.0, "solver diverged\nat iteration 3"));
  // none+spr, default
  v.push_back(record(0, 0, 1, 0, 1, json::parse(R"({"cd": 1e-4, "f1": 0.5})"), true, 2.0));
  v.push_back(record(1, 0, 1, 0, 1, json::parse(R"({"cd": 3e-4, "f1": 0.7})"), true, 2.0));
  return v;
}

void expect_contains(const std::string& md, const std::string& line) {
  EXPECT_NE(md.find(line + "\n"), std::string::npos) << "missing line:\n" << line << "\nin:\n" << md;
}

TEST(Report, TablesHaveTheExpectedNumbers) {
  const Report rep = build_report(fixture(), {"out"});
  const std::string& md = rep.markdown;
  // Consolidation (OCD/OECD x1e4); "none" has no OCD values and gets no row.
  expect_contains(md, "| Consolidation | Parameters | OCD 0% | OCD 0.5% | OECD 0% | OECD 0.5% |");
  expect_contains(md, "| rfeps | default | 0.200 | 0.400 | 0.300 | - |");
  expect_contains(md, "| rfeps | xi=0.01 | 0.100 | 0.200 (1/2) | - | - |");
  EXPECT_EQ(md.find("| none | default |"), std::string::npos);
  // Reconstruction (CD x1e4, ECD x1e2), ceiling first; noise 0.5% default: cube = mean of 2 seeds.
  expect_contains(md, "| Method | Parameters | Noise | CD x1e4 | F1 | NC | ECD x1e2 | EF1 |");
  expect_contains(md, "| GT vs GT (ceiling) | - | - | 0.130 | 0.800 | 0.980 | 0.002 | 0.850 |");
  expect_contains(md, "| rfeps+rpd | default | 0% | 0.200 | 0.700 | 0.930 | 0.300 | 0.700 |");
  expect_contains(md, "| rfeps+rpd | default | 0.5% | 0.600 | 0.400 | - | - | - |");
  expect_contains(md, "| rfeps+rpd | xi=0.01 | 0% | 0.300 | 0.700 | 0.930 | 0.300 | 0.350 |");
  expect_contains(md, "| rfeps+rpd | xi=0.01 | 0.5% | 0.300 (1/2) | - | - | - | - |");
  expect_contains(md, "| none+spr | default | 0% | 2.000 | 0.600 | - | - | - |");
  EXPECT_EQ(md.find("| none+spr | default | 0.5% |"), std::string::npos);
  // Ablation relative to default, over common models.
  expect_contains(md, "### rfeps+rpd, noise 0%");
  expect_contains(md, "| default | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 |");
  expect_contains(md, "| xi=0.01 | 1.500 | 1.000 | 1.000 | 1.000 | 0.500 |");
  expect_contains(md, "### rfeps+rpd, noise 0.5%");
  expect_contains(md, "| default | 1.000 | 1.000 | - | - | - |");
  expect_contains(md, "| xi=0.01 | 0.600 (1/2) | - | - | - | - |");
  EXPECT_EQ(md.find("### none+spr"), std::string::npos);  // a single set: no ablation
  // Mesh health.
  expect_contains(md, "| Method | Parameters | 0% | 0.5% | all | mean wall s |");
  expect_contains(md, "| rfeps+rpd | default | 2/2 | 3/3 | 5/5 | 1.000 |");
  expect_contains(md, "| rfeps+rpd | xi=0.01 | 1/2 | 1/1 | 2/3 | 1.000 |");
  expect_contains(md, "| none+spr | default | 2/2 | - | 2/2 | 2.000 |");
  // Failed cases (first line of the message).
  expect_contains(md, "| wedge/noise0.005/seed1/xi=0.01/rfeps+rpd | solver diverged |");
  expect_contains(md, "- 10 case(s): `{\"mode\":\"samples\",\"n_samples\":100000}`");

  EXPECT_NE(md.find("11 cases (10 ok, 1 failed), 2 models (cube, wedge); experiment abl on dataset toy. "),
            std::string::npos) << md;
  EXPECT_EQ(md.find("several experiments"), std::string::npos);
  const json& s = rep.summary;
  EXPECT_EQ(s["schema_version"], kSummarySchemaVersion);
  EXPECT_EQ(s["experiments"], json::array({"abl"}));
  EXPECT_EQ(s["cases"]["total"], 11);
  EXPECT_EQ(s["cases"]["ok"], 10);
  EXPECT_EQ(s["cases"]["failed"], 1);
  EXPECT_EQ(s["models"], json::parse(R"(["cube", "wedge"])"));
  EXPECT_EQ(s["noise_levels"], json::parse("[0.0, 0.005]"));
  const json& rpd_default = s["reconstruction"][0];
  EXPECT_EQ(rpd_default["method"], "rfeps+rpd");
  EXPECT_EQ(rpd_default["parameter_set"], "default");
  EXPECT_NEAR(rpd_default["by_noise"][0]["metrics"]["cd"]["mean"].get<double>(), 2e-5, 1e-18);
  EXPECT_NEAR(rpd_default["by_noise"][1]["metrics"]["cd"]["mean"].get<double>(), 6e-5, 1e-18);
  EXPECT_EQ(rpd_default["by_noise"][1]["metrics"]["cd"]["models"], 2);
  EXPECT_TRUE(rpd_default["by_noise"][1]["metrics"]["nc"]["mean"].is_null());
  EXPECT_NEAR(s["ceiling"]["cd"]["mean"].get<double>(), 1.3e-5, 1e-18);
  EXPECT_NEAR(s["consolidation"][0]["by_noise"][1]["metrics"]["ocd"]["mean"].get<double>(), 4e-5, 1e-18);
  ASSERT_EQ(s["ablation"].size(), 2u);
  EXPECT_NEAR(s["ablation"][0]["rows"][1]["relative"]["cd"]["ratio"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(s["ablation"][1]["rows"][1]["relative"]["cd"]["ratio"].get<double>(), 0.6, 1e-12);
  EXPECT_EQ(s["ablation"][1]["rows"][1]["relative"]["cd"]["models"], 1);
  EXPECT_EQ(s["mesh_health"][1]["by_noise"][0]["closed_manifold"], 1);
  EXPECT_EQ(s["mesh_health"][2]["by_noise"][0]["single_component"], 0);
  ASSERT_EQ(s["failed"].size(), 1u);
  EXPECT_EQ(s["failed"][0]["id"], "wedge/noise0.005/seed1/xi=0.01/rfeps+rpd");
  EXPECT_EQ(s["failed"][0]["error"], "solver diverged\nat iteration 3");
}

TEST(Report, MergesShardFoldersAndIgnoresBrokenFiles) {
  test::TempDir dir;
  const std::vector<json> recs = fixture();
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const std::string shard = i % 2 ? "shard1" : "shard0";
    test::write_file(dir / (shard + "/" + recs[i]["id"].get<std::string>() + "/case.json"), recs[i].dump(2));
  }
  // A copy of one case in another folder, a truncated record, a non-record JSON, an unrelated file.
  test::write_file(dir / ("copy/" + recs[0]["id"].get<std::string>() + "/case.json"), recs[0].dump());
  test::write_file(dir / "shard0/broken/case.json", recs[1].dump().substr(0, 40));
  test::write_file(dir / "shard1/other/case.json", "{\"hello\": 1}");
  test::write_file(dir / "shard1/notes.json", "{}");

  const Report rep = write_report({dir.str()}, dir.str());
  EXPECT_EQ(rep.summary["cases"]["total"], 11);
  EXPECT_EQ(rep.summary["cases"]["duplicates"].size(), 1u);
  EXPECT_EQ(rep.summary["cases"]["unreadable"].size(), 2u);
  expect_contains(rep.markdown, "| rfeps+rpd | default | 0.5% | 0.600 | 0.400 | - | - | - |");
  EXPECT_EQ(test::read_file(dir / "summary.md"), rep.markdown);
  EXPECT_EQ(json::parse(test::read_file(dir / "summary.json")), rep.summary);

  // The same numbers from the two shard folders given separately (no copy, no broken files).
  test::TempDir out;
  fs::remove_all(dir / "copy");
  fs::remove_all(dir / "shard0/broken");
  fs::remove_all(dir / "shard1/other");
  const Report two = write_report({dir / "shard0", dir / "shard1"}, out.str());
  EXPECT_EQ(two.summary["reconstruction"], build_report(fixture(), {}).summary["reconstruction"]);
  EXPECT_EQ(two.summary["cases"]["duplicates"].size(), 0u);
  EXPECT_THROW(write_report({dir / "nope"}, out.str()), IoError);
}

TEST(Report, FailedDuplicateLosesToOk) {
  std::vector<json> recs = fixture();
  json failed = recs[0];
  failed["status"] = "failed";
  failed["error"] = "killed";
  recs.insert(recs.begin(), failed);
  recs.back()["experiment"] = "other";
  const Report rep = build_report(recs, {});
  EXPECT_EQ(rep.summary["cases"]["failed"], 1);
  EXPECT_NE(rep.markdown.find("experiment abl, other on dataset toy (**several experiments or datasets are mixed"),
            std::string::npos);
  expect_contains(rep.markdown, "| rfeps+rpd | default | 0% | 0.200 | 0.700 | 0.930 | 0.300 | 0.700 |");
}

TEST(Report, FailedCasesAreListedInExperimentOrder) {
  std::vector<json> recs;
  recs.push_back(record(1, 0.005, 1, 0, 0, json{}, true, 1.0, "e3"));
  recs.push_back(record(0, 0.005, 1, 0, 0, json{}, true, 1.0, "e2"));
  recs.push_back(record(0, 0, 1, 1, 0, json{}, true, 1.0, "e1b"));
  recs.push_back(record(0, 0, 1, 0, 0, json{}, true, 1.0, "e1a"));
  const Report rep = build_report(recs, {});
  ASSERT_EQ(rep.summary["failed"].size(), 4u);
  std::vector<std::string> order;
  for (const auto& f : rep.summary["failed"]) order.push_back(f["error"]);
  EXPECT_EQ(order, (std::vector<std::string>{"e1a", "e1b", "e2", "e3"}));
}

TEST(Report, RobustnessTablesAreRelativeToNone) {
  std::vector<json> recs;
  const auto add = [&](int model, const std::string& robustness, int order, double cd, double ef1) {
    json r = record(model, 0, 1, 0, 0, {{"cd", cd}, {"ef1", ef1}}, true);
    r["parameters"]["robustness"] = robustness;
    r["parameters"]["order"]["robustness"] = order;
    r["id"] = r["id"].get<std::string>() + "/" + robustness;
    recs.push_back(r);
  };
  add(0, "none", 0, 1e-5, 0.8);
  add(1, "none", 0, 3e-5, 0.6);
  add(0, "flip=0.1", 1, 3e-5, 0.4);
  add(1, "flip=0.1", 1, 5e-5, 0.3);
  const Report rep = build_report(recs, {});
  const std::string& md = rep.markdown;
  expect_contains(md, "| Method | Parameters | Robustness | Noise | CD x1e4 | F1 | NC | ECD x1e2 | EF1 |");
  expect_contains(md, "| rfeps+rpd | default | flip=0.1 | 0% | 0.400 | - | - | - | 0.350 |");
  expect_contains(md, "### rfeps+rpd, default, noise 0%");
  expect_contains(md, "| Robustness | CD | F1 | NC | ECD | EF1 |");
  expect_contains(md, "| none | 1.000 | - | - | - | 1.000 |");
  expect_contains(md, "| flip=0.1 | 2.000 | - | - | - | 0.500 |");
  ASSERT_EQ(rep.summary["robustness"].size(), 1u);
  EXPECT_NEAR(rep.summary["robustness"][0]["rows"][1]["relative"]["cd"]["ratio"].get<double>(), 2.0, 1e-12);
  EXPECT_TRUE(rep.summary["ablation"].empty());  // a single parameter set
}

TEST(Report, EmptyFolderGivesAnEmptyReport) {
  test::TempDir dir;
  const Report rep = write_report({dir.str()}, dir.str());
  EXPECT_EQ(rep.summary["cases"]["total"], 0);
  EXPECT_NE(rep.markdown.find("No case has reconstruction metrics."), std::string::npos);
  EXPECT_NE(rep.markdown.find("## Failed cases\n\nNone."), std::string::npos);
}


// ---- The comparison layouts (tab:quantitative, tab:quantitative_noisefree), times, health.

const char* const kCons[] = {"none", "rimls", "ear", "rfeps"};

/// A comparison record: 2 models, noise 0 / 0.01. Metrics are a known function of the indices:
/// cd = (model + 1) x (10 ci + ri + 1) x 1e-5, f1 = 0.1 ci + 0.01 ri, nc = 0.9, ecd = cd x 10,
/// ef1 = 0.5 (noise 0) or 0.2; ocd = (model + 1) x (ci + 1) x 1e-5 (the consolidated cloud).
json comparison_record(int model, int noise_index, int ci, const std::string& recon, int ri, int method_order) {
  const std::string models[] = {"cube", "wedge"};
  const double noise = noise_index == 0 ? 0.0 : 0.01;
  const double cd = (model + 1) * (10 * ci + ri + 1) * 1e-5;
  json r = record(model, noise, 1, 0, 0,
                  {{"cd", cd}, {"f1", 0.1 * ci + 0.01 * ri}, {"nc", 0.9}, {"ecd", cd * 10},
                   {"ef1", noise_index == 0 ? 0.5 : 0.2}, {"ocd", (model + 1) * (ci + 1) * 1e-5}},
                  true);
  r["id"] = models[model] + "/noise" + format_number(noise) + "/seed1/default/" + kCons[ci] + "+" + recon;
  r["parameters"]["method"] = {{"consolidation", kCons[ci]}, {"reconstruction", recon}};
  r["parameters"]["order"]["method"] = method_order;
  r["parameters"]["order"]["noise"] = noise_index;
  r["experiment"] = "comparison";
  return r;
}

std::vector<json> comparison_fixture() {
  std::vector<json> v;
  const std::vector<std::string> base = {"gd", "rimls", "spr", "rvd"};
  const std::vector<std::string> ours = {"gd", "rimls", "spr", "rpd", "rvd"};
  for (int model = 0; model < 2; ++model)
    for (int nz = 0; nz < 2; ++nz) {
      int order = 0;
      for (int ci = 0; ci < 4; ++ci) {
        const auto& recons = ci == 3 ? ours : base;
        for (std::size_t k = 0; k < recons.size(); ++k) {
          json r = comparison_record(model, nz, ci, recons[k], static_cast<int>(k), order++);
          // Times: consolidation computed by the first reconstruction, reused by the others.
          r["times"] = {{"consolidation", 2.0 * (ci + 1) + model + nz}, {"reconstruction", 1.0 + k}};
          if (ci != 3) r["times"]["normals"] = 0.5;
          r["consolidation_reuse"] = {{"key", "k"}, {"reused", k > 0}, {"computed_in", "x"}};
          r["wall_time_s"] = 10.0 + static_cast<double>(k);
          // Mesh health: gd leaves holes (boundary edges 4 x (model + 1)), rimls is non-manifold on
          // the wedge, the others are closed 2-manifolds with one component.
          json h = {{"closed", true}, {"manifold", true}, {"n_components", 1}, {"n_boundary_edges", 0},
                    {"n_nonmanifold_edges", 0}};
          if (recons[k] == "gd") h.update({{"closed", false}, {"n_boundary_edges", 4 * (model + 1)}, {"n_components", 2 + nz}});
          if (recons[k] == "rimls" && model == 1) h.update({{"manifold", false}, {"n_nonmanifold_edges", 6}});
          r["mesh_health"] = h;
          r["settings"] = {{"n_samples", 100000}, {"normalization_center", {0.0, 0.0, model * 1.0}},
                           {"normalization_scale", 1.5 + model}};
          v.push_back(r);
        }
      }
    }
  return v;
}

TEST(Report, ComparisonTablesInThePaperLayouts) {
  const Report rep = build_report(comparison_fixture(), {"out"});
  const std::string& md = rep.markdown;
  EXPECT_NE(md.find("68 cases (68 ok, 0 failed), 2 models"), std::string::npos) << md;
  // tab:quantitative: OCD x1e4 = mean over the 2 models of (model + 1)(ci + 1) 0.1 = 0.15 (ci + 1);
  // `none` is the raw input.
  expect_contains(md, "| none | default | 0.150 | 0.150 | - | - |");
  expect_contains(md, "| rfeps | default | 0.600 | 0.600 | - | - |");
  EXPECT_NE(md.find("for `none` (the paper's \"w.o.\") that is the raw noisy input itself"), std::string::npos);
  // tab:quantitative_noisefree, noise 0: CD x1e4 = 1.5 (10 ci + ri + 1) / 10.
  EXPECT_NE(md.find("## Reconstruction x consolidation (paper layout, tab:quantitative_noisefree)"), std::string::npos);
  EXPECT_NE(md.find("### Noise 0%\n"), std::string::npos);
  EXPECT_NE(md.find("### Noise 1%\n"), std::string::npos);
  expect_contains(md, "| Method | CD x1e4 w.o. | CD x1e4 RIMLS | CD x1e4 EAR | CD x1e4 Ours | F1 w.o. | F1 RIMLS | F1 EAR | "
                      "F1 Ours | NC w.o. | NC RIMLS | NC EAR | NC Ours | ECD x1e2 w.o. | ECD x1e2 RIMLS | ECD x1e2 EAR | "
                      "ECD x1e2 Ours | EF1 w.o. | EF1 RIMLS | EF1 EAR | EF1 Ours |");
  // Ceiling (GT vs GT) = mean of the two models' ceilings, in every column.
  expect_contains(md, "| GT vs GT (ceiling) | 0.130 | 0.130 | 0.130 | 0.130 | 0.800 | 0.800 | 0.800 | 0.800 | 0.980 | "
                      "0.980 | 0.980 | 0.980 | 0.002 | 0.002 | 0.002 | 0.002 | 0.850 | 0.850 | 0.850 | 0.850 |");
  // GD (ri 0): CD 0.15, 1.65, 3.15, 4.65; F1 0, 0.1, 0.2, 0.3; ECD x1e2 = CD x1e4 / 10 x 10 x 1e-2 ...
  // ecd = 10 cd -> x1e2: 1e3 cd = CD x1e4 / 10.
  expect_contains(md, "| GD | 0.150 | 1.650 | 3.150 | 4.650 | 0.000 | 0.100 | 0.200 | 0.300 | 0.900 | 0.900 | 0.900 | "
                      "0.900 | 0.015 | 0.165 | 0.315 | 0.465 | 0.500 | 0.500 | 0.500 | 0.500 |");
  // RVD/RPD: rvd (ri 3) for the baselines, rpd (ri 3 of ours) for rfeps; RVD ablation: ours' rvd (ri 4).
  expect_contains(md, "| RVD/RPD | 0.600 | 2.100 | 3.600 | 5.100 | 0.030 | 0.130 | 0.230 | 0.330 | 0.900 | 0.900 | "
                      "0.900 | 0.900 | 0.060 | 0.210 | 0.360 | 0.510 | 0.500 | 0.500 | 0.500 | 0.500 |");
  expect_contains(md, "| RVD (zero weights) | - | - | - | 5.250 | - | - | - | 0.340 | - | - | - | 0.900 | - | - | - | "
                      "0.525 | - | - | - | 0.500 |");
  const json& pn = rep.summary["paper_noisefree"];
  ASSERT_TRUE(pn.is_object());
  ASSERT_EQ(pn["by_noise"].size(), 2u);
  const json& rvd_row = pn["by_noise"][1]["rows"][3];
  EXPECT_EQ(rvd_row["row"], "RVD/RPD");
  EXPECT_EQ(rvd_row["cells"][0]["reconstruction"], "rvd");
  EXPECT_EQ(rvd_row["cells"][3]["reconstruction"], "rpd");
  EXPECT_NEAR(rvd_row["cells"][3]["metrics"]["cd"]["mean"].get<double>(), 1.5 * 34e-5, 1e-15);
  EXPECT_EQ(rvd_row["cells"][3]["metrics"]["cd"]["models"], 2);
  EXPECT_NEAR(rvd_row["cells"][0]["metrics"]["ef1"]["mean"].get<double>(), 0.2, 1e-15);
  EXPECT_NEAR(pn["ceiling"]["cd"]["mean"].get<double>(), 1.3e-5, 1e-18);

  // Wall times: consolidation counted once per computation (reused ones skipped): none has
  // times 2 + model + nz over 4 computations -> median 3; rfeps 8 + ... -> median 9.
  expect_contains(md, "| Consolidation | Parameters | computed | reused | median s | normals median s |");
  expect_contains(md, "| none | default | 4 | 12 | 3.000 | 0.500 |");
  expect_contains(md, "| rfeps | default | 4 | 16 | 9.000 | - |");
  expect_contains(md, "| ear+spr | default | 4 | 3.000 | 12.000 |");
  expect_contains(md, "| rfeps+rvd | default | 4 | 5.000 | 14.000 |");
  const json& tc = rep.summary["times"]["consolidation"];
  ASSERT_EQ(tc.size(), 4u);
  EXPECT_EQ(tc[2]["consolidation"], "ear");
  EXPECT_EQ(tc[2]["computed"], 4);
  EXPECT_DOUBLE_EQ(tc[2]["median_s"].get<double>(), 7.0);

  // Mesh health per method: gd never closed, components 2 or 3 (median 2.5), boundary 4 / 8.
  expect_contains(md, "| none+gd | default | 0/4 | 0/4 | 2.500 | 3 | 6 | 8 | 0 | 0 | - | - |");
  expect_contains(md, "| rimls+rimls | default | 2/4 | 4/4 | 1 | 1 | 0 | 0 | 3 | 6 | - | - |");
  expect_contains(md, "| rfeps+rpd | default | 4/4 | 4/4 | 1 | 1 | 0 | 0 | 0 | 0 | - | - |");
  const json& hd = rep.summary["mesh_health_detail"];
  ASSERT_EQ(hd.size(), 17u);
  EXPECT_EQ(hd[0]["method"], "none+gd");
  EXPECT_EQ(hd[0]["closed_manifold"], 0);
  EXPECT_DOUBLE_EQ(hd[0]["components"]["median"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(hd[0]["boundary_edges"]["max"].get<double>(), 8.0);
  // The older per-noise table reads n_components too.
  EXPECT_EQ(rep.summary["mesh_health"][2]["by_noise"][0]["single_component"], 2);

  // Evaluation settings: one group (the per-model frame is left out), frames kept per model.
  expect_contains(md, "- 68 case(s): `{\"n_samples\":100000}`");
  EXPECT_EQ(rep.summary["settings"].size(), 1u);
  EXPECT_EQ(rep.summary["normalization_by_model"]["wedge"]["normalization_scale"], 2.5);
  EXPECT_EQ(rep.summary["normalization_by_model"]["cube"]["normalization_center"], json::parse("[0.0, 0.0, 0.0]"));
}

TEST(Report, PaperLayoutNeedsTwoMethodsAndTheDefaultSet) {
  // A single method: no comparison layout.
  std::vector<json> one;
  for (const json& r : comparison_fixture())
    if (r["parameters"]["method"]["consolidation"] == "rfeps" && r["parameters"]["method"]["reconstruction"] == "rpd")
      one.push_back(r);
  const Report rep1 = build_report(one, {});
  EXPECT_EQ(rep1.markdown.find("paper layout"), std::string::npos);
  EXPECT_TRUE(rep1.summary["paper_noisefree"].is_null());
  // Baselines only (the rfeps rows still to come): the Ours column is "-", no RVD ablation row,
  // and records of another parameter set are left out.
  std::vector<json> base;
  for (json r : comparison_fixture())
    if (r["parameters"]["method"]["consolidation"] != "rfeps") base.push_back(r);
  json other_set = base[0];
  other_set["parameters"]["parameter_set"] = "xi=0.01";
  other_set["id"] = "cube/noise0/seed1/xi=0.01/none+gd";
  other_set["metrics"]["cd"] = 1.0;
  base.push_back(other_set);
  const Report rep2 = build_report(base, {});
  expect_contains(rep2.markdown, "| GD | 0.150 | 1.650 | 3.150 | - | 0.000 | 0.100 | 0.200 | - | 0.900 | 0.900 | 0.900 | - | "
                                 "0.015 | 0.165 | 0.315 | - | 0.500 | 0.500 | 0.500 | - |");
  EXPECT_EQ(rep2.markdown.find("| RVD (zero weights) |"), std::string::npos);
  EXPECT_EQ(rep2.summary["paper_noisefree"]["by_noise"][0]["rows"].size(), 4u);
}

/// A gated case: model, noise, method ("rfeps+rpd", "none+gd", ...), CD, F1, the mesh's genus and
/// components, and the ground truth's (genus, resolved components).
json gate_record(const std::string& model, double noise, const std::string& method, double cd, double f1, int genus,
                 int comps, int gt_genus = 0, int gt_comps = 1, double ceiling_f1 = 0.85,
                 const std::string& set = "default") {
  const std::string cons = method.substr(0, method.find('+')), recon = method.substr(method.find('+') + 1);
  json r = {{"schema_version", 1},
            {"id", model + "/noise" + format_number(noise) + "/seed1/" + set + "/" + method},
            {"hash", "0123456789abcdef"},
            {"status", "ok"},
            {"parameters",
             {{"model", {{"name", model}, {"kind", "mesh"}}},
              {"noise", noise},
              {"seed", 1},
              {"parameter_set", set},
              {"robustness", ""},
              {"method", {{"consolidation", cons}, {"reconstruction", recon}}}}},
            {"metrics", {{"cd", cd}, {"f1", f1}}},
            {"ceiling", {{"cd", 1e-5}, {"f1", ceiling_f1}}},
            {"mesh_health", {{"closed", true}, {"manifold", true}, {"n_components", comps}, {"genus", genus}}},
            {"ground_truth_topology", {{"genus", gt_genus}, {"resolved_components", gt_comps}}}};
  if (genus < 0) r["mesh_health"]["genus"] = nullptr;
  return r;
}

TEST(Report, FailuresGateEveryCaseAgainstNoneGdOfTheSameInput) {
  std::vector<json> recs = {
      gate_record("a", 0.005, "none+gd", 4e-5, 0.40, -1, 20),
      gate_record("a", 0.005, "rfeps+rpd", 9e-5, 0.60, 0, 1),    // CD > 2 x 4e-5 and > 1.5 x 1e-5: fails
      gate_record("a", 0.005, "rfeps+rpd", 7e-5, 0.60, 0, 1, 0, 1, 0.85, "wide"),  // reference of "default": passes
      gate_record("a", 0, "none+gd", 1e-5, 0.90, -1, 3),
      gate_record("a", 0, "rfeps+rpd", 1.2e-5, 0.84, 0, 1),     // F1 0.06 below: fails
      gate_record("b", 0, "none+gd", 1e-5, 0.90, -1, 3),
      gate_record("b", 0, "rfeps+rpd", 1.1e-5, 0.88, 2, 1),     // genus 2, GT 0: fails
      gate_record("c", 0, "rfeps+rpd", 1.1e-5, 0.88, 2, 1, 0, 1, 0.7),  // no reference, ceiling F1 < 0.8: passes
      gate_record("d", 0, "rfeps+rpd", 1.1e-5, 0.88, 0, 2, 0, 2)};      // components as resolved: passes
  json crashed = gate_record("c", 0.005, "rfeps+rpd", 0, 0, 0, 1);
  crashed["status"] = "failed";
  crashed["error"] = "boom";
  crashed.erase("metrics");
  recs.push_back(crashed);
  const Report rep = build_report(recs, {});
  const json& f = rep.summary["failures"];
  EXPECT_EQ(f["reference"], "none+gd");
  EXPECT_EQ(f["reference_cases"], 3);
  std::vector<std::string> ids;
  for (const json& c : f["cases"]) ids.push_back(c["id"].get<std::string>());
  // In the experiment's order: model, then noise.
  EXPECT_EQ(ids, (std::vector<std::string>{"a/noise0/seed1/default/rfeps+rpd", "a/noise0.005/seed1/default/rfeps+rpd",
                                           "b/noise0/seed1/default/rfeps+rpd", "c/noise0.005/seed1/default/rfeps+rpd"}));
  EXPECT_EQ(f["cases"][0]["reasons"][0].get<std::string>().rfind("f1:", 0), 0u);
  EXPECT_EQ(f["cases"][1]["reasons"][0].get<std::string>().rfind("cd:", 0), 0u);
  EXPECT_EQ(f["cases"][1]["reference"]["id"], "a/noise0.005/seed1/default/none+gd");
  EXPECT_EQ(f["cases"][2]["reasons"][0].get<std::string>().rfind("genus:", 0), 0u);
  EXPECT_EQ(f["cases"][3]["reasons"][0], "error: boom");
  // Counts per method row and noise level: rfeps+rpd default has 6 cases, 5 of them checked (c at
  // noise 0 has neither a reference nor a ceiling F1 of 0.8), 4 failed.
  ASSERT_EQ(f["by_method"].size(), 2u);
  EXPECT_EQ(f["by_method"][0]["method"], "rfeps+rpd");
  EXPECT_EQ(f["by_method"][0]["parameter_set"], "default");
  EXPECT_EQ(f["by_method"][0]["cases"], 6);
  EXPECT_EQ(f["by_method"][0]["checked"], 5);
  EXPECT_EQ(f["by_method"][0]["failed"], 4);
  EXPECT_EQ(f["by_method"][1]["parameter_set"], "wide");
  EXPECT_EQ(f["by_method"][1]["failed"], 0);
  // The Markdown section comes first, before the metric tables.
  const std::size_t fpos = rep.markdown.find("## Failures");
  ASSERT_NE(fpos, std::string::npos);
  EXPECT_LT(fpos, rep.markdown.find("## Consolidation"));
  expect_contains(rep.markdown, "| rfeps+rpd | default | 2/3 | 2/2 | 4/5 |");
  expect_contains(rep.markdown, "| b/noise0/seed1/default/rfeps+rpd | 0.110 (0.100) | 0.880 (0.900) | 2 (0) | 1 (1) | "
                                "genus: 2, ground truth 0 |");
}

}  // namespace
}  // namespace rfeps::batch
