#pragma once
/// \file report_html.h
/// `rfeps report --html`: a static report.html beside summary.md, readable from file:// with nothing
/// fetched: the tables of summary.md (failures first, as there), one SVG plot per metric against the
/// noise level (a line per method and parameter set, mean over models), and a gallery of the cases'
/// preview.png files, filterable by model, noise level and method and sortable by metric, each
/// thumbnail linking to its case folder. Opened as report.html#selftest, the page checks itself
/// (every image loaded, the gallery's filters) and writes the result into #rfeps-selftest, which the
/// browser test reads.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace rfeps::batch {

/// A case record and the path of its folder relative to the report's folder ("" when unknown).
struct HtmlCase {
  nlohmann::json record;
  std::string folder;
  bool has_preview = false;
};

/// Markdown (the subset summary.md uses: # headings, | tables |, paragraphs, `code`) as HTML.
std::string markdown_to_html(const std::string& markdown);

/// The whole page.
std::string report_html(const std::string& summary_markdown, const std::vector<HtmlCase>& cases);

}  // namespace rfeps::batch
