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

}  // namespace
}  // namespace rfeps::batch
