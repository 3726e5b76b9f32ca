#pragma once
/// \file report_detail.h
/// Internals of `rfeps report` shared by its source files (batch/report*.cpp): the flattened case
/// record, per-model aggregation, Markdown table helpers and the report sections. Not installed;
/// the interface is batch/report.h.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace rfeps::batch::detail {

using nlohmann::json;

inline const char* const kReconMetrics[] = {"cd", "f1", "nc", "ecd", "ef1"};
inline const char* const kConsMetrics[] = {"ocd", "oecd"};

/// One case record, flattened.
struct Rec {
  std::string id, model, set, robustness, consolidation, reconstruction, error;
  bool acquisition = false;  ///< the case has an acquisition variant (folded into `robustness`)
  double noise = 0;
  std::uint64_t seed = 0;
  bool ok = false;
  std::size_t order_model = 0, order_set = 0, order_robustness = 0, order_method = 0;
  std::map<std::string, double> metrics, ceiling;
  bool has_health = false, closed_manifold = false, single_component = false;
  double components = -1, boundary_edges = -1, nonmanifold_edges = -1;  ///< -1: not recorded
  double bridged = -1;  ///< coverage.bridged_area_fraction, -1: not recorded
  std::optional<long> genus;  ///< mesh_health.genus (empty: null or not recorded)
  /// ground_truth_topology: genus (empty unless a closed 2-manifold) and resolved components
  /// (-1: not recorded).
  std::optional<long> gt_genus;
  long gt_components = -1;
  double wall_s = -1;
  double consolidation_s = -1, normals_s = -1, reconstruction_s = -1;  ///< times.*, -1: not recorded
  bool consolidation_reused = false;  ///< consolidation_reuse.reused: times copied from another case
  json settings;
  std::string experiment, dataset;
  std::string method() const { return consolidation + "+" + reconstruction; }
};

const json* find(const json& j, const char* key);
std::string str_or(const json& j, const char* key, const std::string& dflt);
std::size_t uint_or(const json& j, const char* key, std::size_t dflt);
std::map<std::string, double> numbers_of(const json& j);
/// An object with id, status and parameters.
bool is_record(const json& r);
Rec flatten(const json& r);

/// Dataset value of a metric over the ok records passing `keep`: mean over models of the mean
/// over that model's records.
struct Agg {
  std::optional<double> mean;
  std::size_t models = 0;
};

template <class Keep>
Agg aggregate(const std::vector<Rec>& recs, Keep keep, const std::string& key, bool from_ceiling) {
  std::map<std::string, std::pair<double, std::size_t>> per_model;
  for (const Rec& r : recs) {
    if (!r.ok || !keep(r)) continue;
    const auto& m = from_ceiling ? r.ceiling : r.metrics;
    const auto it = m.find(key);
    if (it == m.end()) continue;
    auto& acc = per_model[r.model];
    acc.first += it->second;
    acc.second += 1;
  }
  Agg a;
  if (per_model.empty()) return a;
  double sum = 0;
  for (const auto& [model, acc] : per_model) sum += acc.first / static_cast<double>(acc.second);
  a.models = per_model.size();
  a.mean = sum / static_cast<double>(a.models);
  return a;
}

json agg_json(const Agg& a);
std::string fixed3(double v);
std::string cell(const Agg& a, double scale, std::size_t n_models);
std::string noise_text(double noise);
std::string md_escape(std::string s);

/// A table row variant: (method or consolidation name, parameter set, robustness).
struct RowKey {
  std::string method, set, robustness;
  bool operator<(const RowKey& o) const {
    return std::tie(method, set, robustness) < std::tie(o.method, o.set, o.robustness);
  }
};

/// Rows in the experiment's order (method, set, robustness indices of their first record).
std::vector<RowKey> ordered_rows(const std::vector<Rec>& recs, bool consolidation_only);
void table_header(std::ostringstream& md, const std::vector<std::string>& cols);
void table_row(std::ostringstream& md, const std::vector<std::string>& cells);

/// Median of `v` (mean of the two middle values for an even count); nullopt when empty.
std::optional<double> median(std::vector<double> v);
json opt_json(const std::optional<double>& v);
std::string opt_cell(const std::optional<double>& v, bool integer = false);

/// What the per-method sections need of build_report's state.
struct SectionInput {
  const std::vector<Rec>& recs;
  const std::vector<RowKey>& recon_rows;
  const std::vector<double>& noises;
  const std::vector<std::string>& unreadable;
  const std::vector<std::string>& duplicates;
  bool any_robustness = false;
};

/// Table columns: `cols` with "Parameters" (and "Robustness" when `any_robustness`) after the first.
std::vector<std::string> variant_cols(std::vector<std::string> cols, bool any_robustness);
/// Row cells: method, parameter set (and robustness when `any_robustness`), then `rest`.
std::vector<std::string> variant_cells(const RowKey& k, std::vector<std::string> rest, bool any_robustness);

/// The failure gate (eval/failure_gate.h) over every case with metrics, against the none+gd case
/// of the same input (model, noise, seed, robustness; the same parameter set, else "default"):
/// appends summary["failures"] and the Markdown section "Failures".
void append_failures(const std::vector<Rec>& recs, json& summary, std::ostringstream& md);

/// The sections after the metric tables, appended to `summary` and `md` in this order: mesh
/// health (closed 2-manifolds by noise; per method in detail), wall times per method, failed
/// cases, evaluation settings.
void append_health_time_and_settings(const SectionInput& in, json& summary, std::ostringstream& md);

}  // namespace rfeps::batch::detail
