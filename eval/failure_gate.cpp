#include "eval/failure_gate.h"

#include <cstdio>

namespace rfeps::eval {

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

GateVerdict failure_gate(const GateInput& in) {
  GateVerdict v;
  if (in.ref_cd && in.ceiling_cd) {
    v.cd_checked = true;
    if (in.cd > kCdFloorFactor * *in.ref_cd && in.cd > kCdCeilingFactor * *in.ceiling_cd)
      v.reasons.push_back("cd: " + num(in.cd * 1e4) + " x1e4 > 2 x none+gd " + num(*in.ref_cd * 1e4) +
                          " and > 1.5 x ceiling " + num(*in.ceiling_cd * 1e4));
  }
  if (in.ref_f1) {
    v.f1_checked = true;
    if (in.f1 < *in.ref_f1 - kF1Margin)
      v.reasons.push_back("f1: " + num(in.f1) + " < none+gd " + num(*in.ref_f1) + " - 0.05");
  }
  if (in.ceiling_f1 && *in.ceiling_f1 >= kTopologyCeilingF1 && in.gt_genus && in.gt_components) {
    v.topology_checked = true;
    if (!in.genus || *in.genus != *in.gt_genus)
      v.reasons.push_back("genus: " + (in.genus ? std::to_string(*in.genus) : std::string("undefined")) +
                          ", ground truth " + std::to_string(*in.gt_genus));
    if (!in.components || *in.components != *in.gt_components)
      v.reasons.push_back("components: " + (in.components ? std::to_string(*in.components) : std::string("?")) +
                          ", ground truth " + std::to_string(*in.gt_components));
  }
  v.failed = !v.reasons.empty();
  return v;
}

}  // namespace rfeps::eval
