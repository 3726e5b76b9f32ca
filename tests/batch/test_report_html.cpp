// report.html: the Markdown of summary.md as HTML tables, one plot per metric, a gallery card per case.
#include "batch/report_html.h"

#include <gtest/gtest.h>

#include <string>

namespace rfeps::batch {
namespace {

using nlohmann::json;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(ReportHtml, MarkdownTablesHeadingsAndEscaping) {
  const std::string md =
      "# Batch report\n\nSome `a<b` text & **bold**.\n\n| Method | CD |\n|---|---:|\n| rfeps+rpd | 0.1 |\n| x | <2> |\n";
  const std::string h = markdown_to_html(md);
  EXPECT_EQ(count(h, "<h2>Batch report</h2>"), 1u);
  EXPECT_EQ(count(h, "<table"), 1u);
  EXPECT_EQ(count(h, "<tr>"), 3u);
  EXPECT_EQ(count(h, "<th"), 2u);
  EXPECT_EQ(count(h, "<td class=\"num\">"), 2u);  // the right-aligned column
  EXPECT_NE(h.find("<code>a&lt;b</code>"), std::string::npos);
  EXPECT_NE(h.find("&amp; <b>bold</b>"), std::string::npos);
  EXPECT_NE(h.find("&lt;2&gt;"), std::string::npos);
  EXPECT_EQ(h.find("<2>"), std::string::npos);
}

json record(const std::string& model, double noise, const std::string& cons, double f1, bool ok = true) {
  json r = {{"id", model + "/noise" + std::to_string(noise) + "/seed1/default/" + cons + "+rpd"},
            {"status", ok ? "ok" : "failed"},
            {"parameters",
             {{"model", {{"name", model}}},
              {"noise", noise},
              {"parameter_set", "default"},
              {"method", {{"consolidation", cons}, {"reconstruction", "rpd"}}}}}};
  if (ok)
    r["metrics"] = {{"cd", 1e-5}, {"f1", f1}, {"nc", 0.9}, {"ecd", 1e-3}, {"ef1", 0.5}};
  else
    r["error"] = "boom <here>";
  return r;
}

TEST(ReportHtml, PlotsPerMetricAndACardPerCase) {
  std::vector<HtmlCase> cases = {{record("cube", 0, "rfeps", 0.8), "cube/a", true},
                                 {record("cube", 0.005, "rfeps", 0.7), "cube/b", true},
                                 {record("sphere", 0, "none", 0.6), "sphere/a", false},
                                 {record("sphere", 0.005, "none", 0, false), "", false}};
  const std::string h = report_html("# Batch report\n", cases);
  EXPECT_EQ(count(h, "<svg class=\"plot\""), 5u);        // CD, F1, NC, ECD, EF1
  EXPECT_EQ(count(h, "<polyline"), 10u);                 // two series each
  EXPECT_EQ(count(h, "<div class=\"card"), 4u);
  EXPECT_EQ(count(h, "<div class=\"card failed\""), 1u);
  EXPECT_EQ(count(h, "<img src=\""), 2u);                // only cases with a preview
  EXPECT_NE(h.find("<img src=\"cube/a/preview.png\""), std::string::npos);
  EXPECT_NE(h.find("boom &lt;here&gt;"), std::string::npos);
  EXPECT_NE(h.find("data-model=\"sphere\""), std::string::npos);
  EXPECT_NE(h.find("<option value=\"none+rpd\">"), std::string::npos);
  // Nothing is fetched: the only URLs are the plots' SVG namespace.
  EXPECT_EQ(count(h, "http://"), count(h, "xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_EQ(count(h, "https://"), 0u);
}

}  // namespace
}  // namespace rfeps::batch
