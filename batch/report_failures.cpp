// `rfeps report`'s "Failures" section: the failure gate of eval/failure_gate.h over every case.
#include "batch/report_detail.h"
#include "eval/failure_gate.h"

#include <array>
#include <map>
#include <set>
#include <tuple>

namespace rfeps::batch::detail {

namespace {

constexpr const char* kReference = "none+gd";

using InputKey = std::tuple<std::string, double, std::uint64_t, std::string, std::string>;  // model, noise, seed, set, robustness

std::optional<double> metric(const std::map<std::string, double>& m, const char* k) {
  const auto it = m.find(k);
  return it == m.end() ? std::nullopt : std::optional<double>(it->second);
}

json opt_long(const std::optional<long>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

void append_failures(const std::vector<Rec>& recs, json& summary, std::ostringstream& md) {
  std::map<InputKey, const Rec*> refs;
  for (const Rec& r : recs)
    if (r.ok && r.method() == kReference) refs[{r.model, r.noise, r.seed, r.set, r.robustness}] = &r;
  const auto reference_of = [&](const Rec& r) -> const Rec* {
    auto it = refs.find({r.model, r.noise, r.seed, r.set, r.robustness});
    if (it == refs.end()) it = refs.find({r.model, r.noise, r.seed, "default", r.robustness});
    return it == refs.end() ? nullptr : it->second;
  };

  json cases = json::array();
  std::map<RowKey, std::map<double, std::array<std::size_t, 3>>> counts;  // cases, checked, failed
  std::vector<RowKey> order;
  std::ostringstream t;
  for (const Rec& r : recs) {
    if (r.method() == kReference) continue;
    const RowKey k{r.method(), r.set, r.robustness};
    if (!counts.count(k)) order.push_back(k);
    auto& c = counts[k][r.noise];
    ++c[0];
    json e = {{"id", r.id}, {"method", r.method()}, {"parameter_set", r.set}, {"robustness", r.robustness},
              {"model", r.model}, {"noise", r.noise}, {"seed", r.seed}};
    std::string why;
    if (!r.ok) {
      ++c[1];
      ++c[2];
      e["reasons"] = {"error: " + r.error};
      why = "error: " + r.error;
    } else {
      const auto cd = metric(r.metrics, "cd"), f1 = metric(r.metrics, "f1");
      if (!cd || !f1) continue;  // no ground truth: nothing to gate
      eval::GateInput in;
      in.cd = *cd;
      in.f1 = *f1;
      in.genus = r.genus;
      if (r.components >= 0) in.components = static_cast<long>(r.components);
      const Rec* ref = reference_of(r);
      if (ref) {
        in.ref_cd = metric(ref->metrics, "cd");
        in.ref_f1 = metric(ref->metrics, "f1");
      }
      in.ceiling_cd = metric(r.ceiling, "cd");
      in.ceiling_f1 = metric(r.ceiling, "f1");
      in.gt_genus = r.gt_genus;
      if (r.gt_components >= 0) in.gt_components = r.gt_components;
      const eval::GateVerdict v = eval::failure_gate(in);
      if (v.cd_checked || v.f1_checked || v.topology_checked) ++c[1];
      if (!v.failed) continue;
      ++c[2];
      e["reasons"] = v.reasons;
      e["cd"] = in.cd;
      e["f1"] = in.f1;
      e["reference"] = ref ? json{{"id", ref->id}, {"cd", opt_json(in.ref_cd)}, {"f1", opt_json(in.ref_f1)}} : json(nullptr);
      e["ceiling"] = {{"cd", opt_json(in.ceiling_cd)}, {"f1", opt_json(in.ceiling_f1)}};
      e["genus"] = opt_long(in.genus);
      e["gt_genus"] = opt_long(in.gt_genus);
      e["components"] = opt_long(in.components);
      e["gt_components"] = opt_long(in.gt_components);
      for (const std::string& s : v.reasons) why += (why.empty() ? "" : "; ") + s;
      table_row(t, {md_escape(r.id), fixed3(in.cd * 1e4) + (in.ref_cd ? " (" + fixed3(*in.ref_cd * 1e4) + ")" : ""),
                    fixed3(in.f1) + (in.ref_f1 ? " (" + fixed3(*in.ref_f1) + ")" : ""),
                    (in.genus ? std::to_string(*in.genus) : std::string("-")) + " (" +
                        (in.gt_genus ? std::to_string(*in.gt_genus) : std::string("-")) + ")",
                    (in.components ? std::to_string(*in.components) : std::string("-")) + " (" +
                        (in.gt_components ? std::to_string(*in.gt_components) : std::string("-")) + ")",
                    md_escape(why)});
      cases.push_back(e);
      continue;
    }
    table_row(t, {md_escape(r.id), "-", "-", "-", "-", md_escape(why)});
    cases.push_back(e);
  }

  std::set<double> noise_set;
  for (const auto& [k, by] : counts)
    for (const auto& [nz, c] : by) noise_set.insert(nz);
  json by_method = json::array();
  std::ostringstream ct;
  for (const RowKey& k : order) {
    json bn = json::array();
    std::vector<std::string> cells = {md_escape(k.method), md_escape(k.set)};
    if (!k.robustness.empty()) cells.push_back(md_escape(k.robustness));
    std::size_t tot[3] = {0, 0, 0};
    for (double nz : noise_set) {
      const auto it = counts[k].find(nz);
      const std::array<std::size_t, 3> c = it == counts[k].end() ? std::array<std::size_t, 3>{0, 0, 0} : it->second;
      bn.push_back({{"noise", nz}, {"cases", c[0]}, {"checked", c[1]}, {"failed", c[2]}});
      for (int i = 0; i < 3; ++i) tot[i] += c[static_cast<std::size_t>(i)];
      cells.push_back(c[1] ? std::to_string(c[2]) + "/" + std::to_string(c[1]) : "-");
    }
    cells.push_back(tot[1] ? std::to_string(tot[2]) + "/" + std::to_string(tot[1]) : "-");
    by_method.push_back({{"method", k.method}, {"parameter_set", k.set}, {"robustness", k.robustness},
                         {"by_noise", bn}, {"cases", tot[0]}, {"checked", tot[1]}, {"failed", tot[2]}});
    table_row(ct, cells);
  }
  summary["failures"] = {
      {"reference", kReference},
      {"rule",
       "a case fails when CD > 2 x CD(none+gd on the same input) and CD > 1.5 x CD(GT vs GT); or F1 < F1(none+gd) - "
       "0.05; or, where the GT-vs-GT F1 >= 0.8 and the GT is a closed 2-manifold, its genus or component count "
       "differs from the GT's (GT components closer than the F1 threshold count as one); or it ended in an error"},
      {"constants",
       {{"cd_floor_factor", eval::kCdFloorFactor}, {"cd_ceiling_factor", eval::kCdCeilingFactor},
        {"f1_margin", eval::kF1Margin}, {"topology_ceiling_f1", eval::kTopologyCeilingF1}}},
      {"reference_cases", refs.size()},
      {"by_method", by_method},
      {"cases", cases}};

  md << "\n## Failures\n\nThe failure gate (`eval/failure_gate.h`): a case fails when its CD exceeds both 2x that of "
        "`none+gd` (greedy Delaunay on the raw points of the same input) and 1.5x the GT-vs-GT CD, when its F1 is more "
        "than 0.05 below `none+gd`'s, when its genus or component count differs from the ground truth's where the "
        "GT-vs-GT F1 is >= 0.8 (GT components closer than the F1 threshold count as one), or when it ended in an "
        "error. `none+gd` itself is the reference and is not gated.";
  if (refs.empty()) md << " **No `none+gd` case in these folders: only the topology criterion and errors apply.**";
  md << "\n\n";
  if (order.empty()) {
    md << "No gated case.\n";
    return;
  }
  bool any_rob = false;
  for (const RowKey& k : order) any_rob = any_rob || !k.robustness.empty();
  std::vector<std::string> cols = {"Method", "Parameters"};
  if (any_rob) cols.push_back("Robustness");
  for (double nz : noise_set) cols.push_back(noise_text(nz));
  cols.push_back("all");
  table_header(md, cols);
  md << ct.str();
  md << "\nFailed cases / gated cases.\n\n";
  if (cases.empty()) {
    md << "No case fails.\n";
    return;
  }
  table_header(md, {"Case", "CD x1e4 (none+gd)", "F1 (none+gd)", "genus (GT)", "components (GT)", "why"});
  md << t.str();
}

}  // namespace rfeps::batch::detail
