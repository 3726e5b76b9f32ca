#pragma once
/// \file report.h
/// `rfeps report`: aggregates the case.json files of one or several batch output folders into
/// summary.json and summary.md (Markdown tables in the paper's layouts).
///
/// Conventions: metric values in case.json are raw (`metrics` and `ceiling` hold cd, f1, nc, ecd,
/// ef1, ocd, oecd; issue 3); the dataset value is the arithmetic mean over models of the per-model
/// value, itself the mean over that model's seeds. Markdown prints CD, OCD and OECD x1e4 and ECD
/// x1e2 (paper Tables tab:quantitative and tab:quantitative_noisefree); summary.json keeps raw values.
/// A cell averaged over fewer models than the dataset has is marked "(k/n)". The ablation table
/// divides the dataset mean of each set by that of the "default" set over the models that have
/// both (paper Table tab:ablation), per method, robustness option and noise level; the robustness
/// table does the same for the robustness options against "none" (paper Sec. sec:limitation).
/// With more than one method combination (parameter set "default", no perturbation), the paper's
/// comparison layout tab:quantitative_noisefree follows: per noise level, rows GD, RIMLS, SPR,
/// RVD/RPD (rpd where a consolidation has it, else rvd), an "RVD (zero weights)" row for
/// consolidations with both, columns w.o./RIMLS/EAR/Ours per metric, and the GT-vs-GT ceiling
/// row (summary.json `paper_noisefree`). Wall times per method are medians: consolidation once per
/// computation (records with `consolidation_reuse.reused` carry the time of the case that computed
/// it and are counted as reused), reconstruction and whole case per case (`times`). Mesh health per
/// method: closed 2-manifold and single-component counts, median/max components, boundary and
/// non-manifold edges (`mesh_health_detail`). Evaluation settings are grouped without the per-model
/// normalization frame (kept in `normalization_by_model`).

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace rfeps::batch {

/// Version of the summary.json layout.
inline constexpr int kSummarySchemaVersion = 1;

struct Report {
  nlohmann::json summary;  ///< the content of summary.json
  std::string markdown;    ///< the content of summary.md
};

/// All case.json files found recursively under `dirs` (sorted paths). Files that do not parse as
/// a case record (an object with id, status and parameters) are appended to `unreadable`.
/// Throws IoError when a folder does not exist.
std::vector<nlohmann::json> collect_case_records(const std::vector<std::string>& dirs,
                                                 std::vector<std::string>& unreadable);

/// Builds the report from case records (duplicates of an id: an "ok" record wins over a failed one,
/// otherwise the first; the others are listed as duplicates). `sources` and `unreadable` are
/// recorded in the summary.
Report build_report(const std::vector<nlohmann::json>& records, const std::vector<std::string>& sources,
                    const std::vector<std::string>& unreadable = {});

/// collect_case_records + build_report, then writes `<out_dir>/summary.json` and
/// `<out_dir>/summary.md` atomically; with `html`, also `<out_dir>/report.html` (report_html.h),
/// whose links to the case folders are relative to out_dir. Returns the report.
Report write_report(const std::vector<std::string>& dirs, const std::string& out_dir, bool html = false);

}  // namespace rfeps::batch
