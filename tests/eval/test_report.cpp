#include "eval/report.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "fixtures.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

namespace rfeps::eval {
namespace {

using nlohmann::json;

EvalResult full_result(bool with_points, bool with_curves) {
  static const TriangleMesh G = test::make_cube(1.0, 1);
  static const TriangleMesh R = test::make_cube(1.01, 2);
  static const FeatureCurves C = test::cube_edges(1.0);
  static const Points P = gt::sample_surface(G, 2000, 9).P;
  EvalParams p;
  p.n_samples = 20000;
  p.seed = 7;
  EvalInputs in;
  in.gt = &G;
  in.reconstruction = &R;
  if (with_points) in.points = &P;
  if (with_curves) in.gt_features = &C;
  return evaluate(in, p);
}

TEST(EvalReport, ContractKeysHoldTheRawValues) {
  const EvalResult r = full_result(true, true);
  const json j = json::parse(report_json(r, {"gt.ply", "rec.ply", "pts.ply", "dihedral:30"}));
  EXPECT_EQ(j.at("schema_version"), kReportSchemaVersion);
  const json& m = j.at("metrics");
  EXPECT_EQ(m.at("cd").get<double>(), r.reconstruction->cd);
  EXPECT_EQ(m.at("f1").get<double>(), r.reconstruction->f1);
  EXPECT_EQ(m.at("nc").get<double>(), r.reconstruction->nc);
  EXPECT_EQ(m.at("ecd").get<double>(), r.reconstruction->ecd);
  EXPECT_EQ(m.at("ef1").get<double>(), r.reconstruction->ef1);
  EXPECT_EQ(m.at("ocd").get<double>(), r.consolidation->ocd);
  EXPECT_EQ(m.at("oecd").get<double>(), *r.consolidation->oecd);
  const json& c = j.at("ceiling");
  for (const char* k : {"cd", "f1", "nc", "ecd", "ef1"}) EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_EQ(c.at("cd").get<double>(), r.ceiling->cd);
  EXPECT_FALSE(c.contains("ocd"));
  const json& s = j.at("settings");
  EXPECT_EQ(s.at("normalization"), "unit_diagonal");
  EXPECT_EQ(s.at("n_samples"), 20000);
  EXPECT_EQ(s.at("seeds").at("gt"), 7);
  EXPECT_EQ(s.at("seeds").at("reconstruction"), 8);
  EXPECT_EQ(s.at("seeds").at("ceiling"), 9);
  EXPECT_EQ(s.at("f1_threshold"), 0.003);
  EXPECT_EQ(s.at("edge_radius"), 0.004);
  EXPECT_EQ(s.at("edge_max_abs_dot"), 0.2);
  EXPECT_EQ(s.at("ef1_threshold"), 0.005);
  EXPECT_EQ(s.at("distance_mode"), "samples");
  EXPECT_EQ(s.at("ocd_squared"), true);
  EXPECT_EQ(s.at("oecd_feature_distance"), 0.005);
  const json& h = j.at("mesh_health");
  EXPECT_EQ(h.at("n_faces"), 48);
  EXPECT_EQ(h.at("n_boundary_edges"), 0);
  EXPECT_EQ(h.at("genus"), 0);
  EXPECT_EQ(j.at("flags").at("no_gt_edge_samples"), false);
  EXPECT_EQ(j.at("flags").at("oecd_no_points"), false);
  EXPECT_EQ(j.at("edge_samples").at("gt"), r.reconstruction->n_edge_samples_gt);
  EXPECT_EQ(j.at("edge_samples").at("reconstruction"), r.reconstruction->n_edge_samples_rec);
  EXPECT_EQ(j.at("inputs").at("mesh"), "rec.ply");
  EXPECT_TRUE(j.at("timings_s").contains("total"));
}

TEST(EvalReport, OnlyApplicableMetricsAreWritten) {
  const EvalResult r = full_result(true, false);
  const json j = json::parse(report_json(r, {"gt.ply", "rec.ply", "", ""}));
  EXPECT_TRUE(j.at("metrics").contains("ocd"));
  EXPECT_FALSE(j.at("metrics").contains("oecd"));  // no GT curves
  EXPECT_TRUE(j.at("inputs").at("points").is_null());
  const json k = json::parse(report_json(full_result(false, false), {"gt.ply", "rec.ply", "", ""}));
  EXPECT_FALSE(k.at("metrics").contains("ocd"));
  EXPECT_TRUE(k.at("metrics").contains("cd"));
}

TEST(EvalReport, SummaryScalesAsThePaper) {
  const EvalResult r = full_result(true, true);
  const std::string s = format_summary(r);
  char cd[32];
  std::snprintf(cd, sizeof cd, "%.4f", r.reconstruction->cd * 1e4);
  EXPECT_NE(s.find(cd), std::string::npos) << s;
  char ecd[32];
  std::snprintf(ecd, sizeof ecd, "%.4f", r.reconstruction->ecd * 1e2);
  EXPECT_NE(s.find(ecd), std::string::npos) << s;
  EXPECT_NE(s.find("GT-vs-GT"), std::string::npos);
  EXPECT_NE(s.find("unit_diagonal"), std::string::npos);
  EXPECT_NE(s.find("OECD"), std::string::npos);
}

TEST(EvalReport, WriteIsAtomicAndReadable) {
  const auto dir = std::filesystem::temp_directory_path() / "rfeps_test_report";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "r.json").string();
  const EvalResult r = full_result(false, false);
  write_report(path, r, {"gt.ply", "", "", ""});
  const json j = json::parse(read_text_file(path));
  EXPECT_EQ(j.at("schema_version"), kReportSchemaVersion);
  EXPECT_THROW(write_report((dir / "missing" / "r.json").string(), r, {}), IoError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rfeps::eval
