#include "app/gate.h"

#include "baselines/advancing_front.h"
#include "core/stopwatch.h"
#include "eval/failure_gate.h"
#include "eval/metrics.h"

namespace rfeps::app {

using nlohmann::json;

namespace {
std::optional<double> num(const json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number()) return std::nullopt;
  return j[a][b].get<double>();
}
std::optional<long> integer(const json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number_integer()) return std::nullopt;
  return j[a][b].get<long>();
}
}  // namespace

json gate_reference(const PointCloud& input, const config::PipelineConfig& cfg, const GroundTruthRef& gt) {
  const Stopwatch sw;
  // none+gd with gd's default parameters, as the batch's none+gd cases; unoriented, since CD and
  // F1 do not depend on the faces' orientation (the batch's none+gd orients them with PCA normals:
  // the same faces, so the same CD and F1 up to the evaluation's surface samples, which follow
  // each face's vertex order).
  PointCloud raw;
  raw.P = input.P;
  baselines::AdvancingFrontParams gp;
  gp.orient = false;
  const TriangleMesh mesh = baselines::advancing_front_reconstruct(raw, gp).mesh;
  eval::EvalParams ep = cfg.evaluation;
  ep.ceiling = false;
  ep.health = false;
  eval::EvalInputs ei;
  ei.gt = gt.mesh;
  ei.reconstruction = &mesh;
  const eval::EvalResult er = eval::evaluate(ei, ep);
  return {{"method", "none+gd"}, {"cd", er.reconstruction->cd}, {"f1", er.reconstruction->f1}, {"seconds", sw.seconds()}};
}

json gate_verdict(const json& report, const json& reference) {
  eval::GateInput in;
  in.cd = num(report, "metrics", "cd").value_or(0);
  in.f1 = num(report, "metrics", "f1").value_or(0);
  in.genus = integer(report, "mesh_health", "genus");
  in.components = integer(report, "mesh_health", "n_components");
  in.ref_cd = reference.at("cd").get<double>();
  in.ref_f1 = reference.at("f1").get<double>();
  in.ceiling_cd = num(report, "ceiling", "cd");
  in.ceiling_f1 = num(report, "ceiling", "f1");
  in.gt_genus = integer(report, "ground_truth_topology", "genus");
  in.gt_components = integer(report, "ground_truth_topology", "resolved_components");
  const eval::GateVerdict v = eval::failure_gate(in);
  return {{"reference", reference},
          {"failed", v.failed},
          {"reasons", v.reasons},
          {"checked", {{"cd", v.cd_checked}, {"f1", v.f1_checked}, {"topology", v.topology_checked}}}};
}

}  // namespace rfeps::app
