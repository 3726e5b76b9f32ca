#include "config/consolidation_json.h"

#include "config/object_io.h"
#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace rfeps::config {

namespace {

using detail::ObjectReader;
using detail::ObjectWriter;
using detail::section;
using detail::validated;

using nlohmann::json;

const std::vector<std::pair<std::string, pipeline::OutlierMode>> kOutlierMode = {
    {"auto", pipeline::OutlierMode::Auto}, {"off", pipeline::OutlierMode::Off}};
const std::vector<std::pair<std::string, pipeline::DenoiseScaling>> kScaling = {
    {"paper", pipeline::DenoiseScaling::Paper}, {"normalized", pipeline::DenoiseScaling::Normalized}};
const std::vector<std::pair<std::string, pipeline::NormalOrientation>> kOrientation = {
    {"mst", pipeline::NormalOrientation::Mst},
    {"patches", pipeline::NormalOrientation::Patches},
    {"input_normals", pipeline::NormalOrientation::InputNormals}};
const std::vector<std::pair<std::string, pipeline::EdgeZoneMethod>> kZoneMethod = {
    {"transport", pipeline::EdgeZoneMethod::Transport}, {"kmeans", pipeline::EdgeZoneMethod::KMeans}};
const std::vector<std::pair<std::string, pipeline::EdgeZoneCost>> kZoneCost = {
    {"weighted_mean", pipeline::EdgeZoneCost::WeightedMean}, {"sum", pipeline::EdgeZoneCost::Sum}};
const std::vector<std::pair<std::string, pipeline::RegularizationMethod>> kRegMethod = {
    {"transport", pipeline::RegularizationMethod::Transport}, {"kmeans", pipeline::RegularizationMethod::KMeans}};
const std::vector<std::pair<std::string, pipeline::TargetPick>> kPick = {
    {"count", pipeline::TargetPick::Count}, {"plane", pipeline::TargetPick::Plane}};
const std::vector<std::pair<std::string, pipeline::RefineScope>> kScope = {
    {"edge_zone", pipeline::RefineScope::EdgeZone},
    {"near_edge_zone", pipeline::RefineScope::NearEdgeZone},
    {"all", pipeline::RefineScope::All}};
const std::vector<std::pair<std::string, pipeline::PerturbationStage>> kStage = {
    {"none", pipeline::PerturbationStage::None},
    {"before_edge_zone", pipeline::PerturbationStage::BeforeEdgeZone},
    {"before_edge_points", pipeline::PerturbationStage::BeforeEdgePoints}};

// Every key of the consolidation section, once: read by ObjectReader, written by ObjectWriter.
template <class IO>
void visit(IO& r, pipeline::ConsolidationParams& p) {
  r.boolean("renormalize_after_refinement", p.renormalize_after_refinement);
  section(r, "neighbourhood", [&](IO& s) {
    s.number("radius", p.neighbourhood.radius);
    s.integer("spacing_k", p.neighbourhood.spacing_k);
    s.number("noisy_radius", p.neighbourhood.noisy_radius);
    s.number("noise_threshold", p.neighbourhood.noise_threshold);
    s.number("max_noise_ratio", p.neighbourhood.max_noise_ratio);
  });
  section(r, "denoise", [&](IO& s) {
    s.number("xi", p.denoise.xi);
    s.enumeration("scaling", p.denoise.scaling, kScaling);
    s.enumeration("orientation", p.denoise.orientation, kOrientation);
    section(s, "patch_orientation", [&](IO& o) {
      section(o, "parity", [&](IO& q) {
        q.boolean("enabled", p.denoise.patch_orientation.parity.enabled);
        q.boolean("thin_sheets", p.denoise.patch_orientation.parity.thin_sheets);
      });
    });
    s.boolean("sharp_normals", p.denoise.sharp_normals);
    s.boolean("side_aware", p.denoise.side_aware);
    s.number("sharp_curvature_f", p.denoise.sharp_curvature_f);
    s.number("filter_angle_deg", p.denoise.filter_angle_deg);
    s.number("max_offset_noise", p.denoise.max_offset_noise);
    s.integer("max_iterations", p.denoise.max_iterations);
  });
  section(r, "edge_zone", [&](IO& s) {
    s.enumeration("method", p.edge_zone.method, kZoneMethod);
    s.number("epsilon", p.edge_zone.epsilon);
    s.number("angle_deg", p.edge_zone.angle_deg);
    s.number("cost_threshold", p.edge_zone.cost_threshold);
    s.enumeration("cost", p.edge_zone.cost, kZoneCost);
    s.boolean("corner_targets", p.edge_zone.corner_targets);
    s.boolean("faces_meet", p.edge_zone.faces_meet);
  });
  section(r, "normal_regularization", [&](IO& s) {
    s.enumeration("method", p.normal_regularization.method, kRegMethod);
    s.enumeration("pick", p.normal_regularization.pick, kPick);
    s.number("support_radius", p.normal_regularization.support_radius);
    s.number("curvature_f", p.normal_regularization.curvature_f);
  });
  section(r, "refine_points", [&](IO& s) {
    s.enumeration("scope", p.refine_points.scope, kScope);
    s.number("angle_deg", p.refine_points.angle_deg);
  });
  section(r, "edge_points", [&](IO& s) {
    s.number("mu", p.edge_points.mu);
    s.number("max_shift", p.edge_points.max_shift);
    s.integer("min_other_side", p.edge_points.min_other_side);
    s.number("fill_gap_length", p.edge_points.fill_gap_length);
  });
  section(r, "outliers", [&](IO& s) { s.enumeration("mode", p.outliers.mode, kOutlierMode); });
  section(r, "perturbation", [&](IO& s) {
    s.enumeration("stage", p.perturbation.stage, kStage);
    s.number("flip_fraction", p.perturbation.flip_fraction);
    s.number("tau", p.perturbation.tau);
    s.unsigned64("seed", p.perturbation.seed);
  });
}

}  // namespace

pipeline::ConsolidationParams consolidation_from_json(const json& j, const std::string& path) {
  pipeline::ConsolidationParams p;
  ObjectReader r(j, path);
  visit(r, p);
  r.finish();
  validated(p.neighbourhood, path + ".neighbourhood");
  validated(p.denoise, path + ".denoise");
  validated(p.edge_zone, path + ".edge_zone");
  validated(p.normal_regularization, path + ".normal_regularization");
  validated(p.refine_points, path + ".refine_points");
  validated(p.edge_points, path + ".edge_points");
  validated(p.perturbation, path + ".perturbation");
  return p;
}

json consolidation_to_json(const pipeline::ConsolidationParams& p) {
  ObjectWriter w;
  pipeline::ConsolidationParams q = p;
  visit(w, q);
  return std::move(w.value());
}

}  // namespace rfeps::config
