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

const std::vector<std::pair<std::string, pipeline::DenoiseScaling>> kScaling = {
    {"paper", pipeline::DenoiseScaling::Paper}, {"normalized", pipeline::DenoiseScaling::Normalized}};
const std::vector<std::pair<std::string, pipeline::FilterSource>> kFilterSource = {
    {"input", pipeline::FilterSource::Input}, {"denoised", pipeline::FilterSource::Denoised}};
const std::vector<std::pair<std::string, pipeline::NormalOrientation>> kOrientation = {
    {"mst", pipeline::NormalOrientation::Mst},
    {"patches", pipeline::NormalOrientation::Patches},
    {"input_normals", pipeline::NormalOrientation::InputNormals}};
const std::vector<std::pair<std::string, pipeline::PatchPropagation>> kPropagation = {
    {"spanning_tree", pipeline::PatchPropagation::SpanningTree},
    {"agglomerative", pipeline::PatchPropagation::Agglomerative}};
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
const std::vector<std::pair<std::string, pipeline::EdgePointSolve>> kEdgeSolve = {
    {"exact", pipeline::EdgePointSolve::Exact}, {"truncated", pipeline::EdgePointSolve::Truncated}};
const std::vector<std::pair<std::string, pipeline::RefineSolver>> kRefineSolver = {
    {"gauss_newton", pipeline::RefineSolver::GaussNewton}, {"lbfgs", pipeline::RefineSolver::Lbfgs}};
const std::vector<std::pair<std::string, pipeline::PerturbationStage>> kStage = {
    {"none", pipeline::PerturbationStage::None},
    {"before_edge_zone", pipeline::PerturbationStage::BeforeEdgeZone},
    {"before_edge_points", pipeline::PerturbationStage::BeforeEdgePoints}};

// Every key of the consolidation section, once: read by ObjectReader, written by ObjectWriter.
template <class IO>
void visit(IO& r, pipeline::ConsolidationParams& p) {
  r.boolean("normalize", p.normalize);
  r.boolean("renormalize_after_refinement", p.renormalize_after_refinement);
  r.boolean("spatial_order", p.spatial_order);
  section(r, "neighbourhood", [&](IO& s) {
    s.number("radius", p.neighbourhood.radius);
    s.integer("spacing_k", p.neighbourhood.spacing_k);
    s.integer("min_points", p.neighbourhood.min_points);
    s.number("noisy_radius", p.neighbourhood.noisy_radius);
    s.number("noise_threshold", p.neighbourhood.noise_threshold);
  });
  section(r, "denoise", [&](IO& s) {
    s.number("xi", p.denoise.xi);
    s.enumeration("scaling", p.denoise.scaling, kScaling);
    s.enumeration("orientation", p.denoise.orientation, kOrientation);
    section(s, "patch_orientation", [&](IO& o) {
      o.number("smooth_angle_deg", p.denoise.patch_orientation.smooth_angle_deg);
      o.number("patch_angle_deg", p.denoise.patch_orientation.patch_angle_deg);
      o.number("crease_angle_deg", p.denoise.patch_orientation.crease_angle_deg);
      o.number("crease_noise_factor", p.denoise.patch_orientation.crease_noise_factor);
      o.integer("min_crease_patch_points", p.denoise.patch_orientation.min_crease_patch_points);
      o.enumeration("propagation", p.denoise.patch_orientation.propagation, kPropagation);
      o.integer("min_support", p.denoise.patch_orientation.min_support);
      section(o, "parity", [&](IO& q) {
        pipeline::RayParityParams& pp = p.denoise.patch_orientation.parity;
        q.boolean("enabled", pp.enabled);
        q.number("disc_radius", pp.disc_radius);
        q.number("gap", pp.gap);
        q.integer("rays_per_patch", pp.rays_per_patch);
        q.number("majority", pp.majority);
        q.number("mixed_fraction", pp.mixed_fraction);
        q.integer("min_decided", pp.min_decided);
        q.number("min_decided_fraction", pp.min_decided_fraction);
        q.boolean("thin_sheets", pp.thin_sheets);
      });
    });
    s.boolean("sharp_normals", p.denoise.sharp_normals);
    s.boolean("side_aware", p.denoise.side_aware);
    s.number("sharp_curvature_f", p.denoise.sharp_curvature_f);
    s.number("filter_angle_deg", p.denoise.filter_angle_deg);
    s.number("max_offset_noise", p.denoise.max_offset_noise);
    s.enumeration("filter_source", p.denoise.filter_source, kFilterSource);
    s.integer("filter_first_iterations", p.denoise.filter_first_iterations);
    s.integer("max_iterations", p.denoise.max_iterations);
    s.number("relative_tolerance", p.denoise.relative_tolerance);
    s.integer("memory", p.denoise.memory);
  });
  section(r, "edge_zone", [&](IO& s) {
    s.enumeration("method", p.edge_zone.method, kZoneMethod);
    s.number("epsilon", p.edge_zone.epsilon);
    s.boolean("distance_weights", p.edge_zone.distance_weights);
    s.number("angle_deg", p.edge_zone.angle_deg);
    s.number("cost_threshold", p.edge_zone.cost_threshold);
    s.boolean("corner_targets", p.edge_zone.corner_targets);
    s.boolean("faces_meet", p.edge_zone.faces_meet);
    s.number("corner_max_angle_deg", p.edge_zone.corner_max_angle_deg);
    s.enumeration("cost", p.edge_zone.cost, kZoneCost);
    s.integer("max_iterations", p.edge_zone.max_iterations);
  });
  section(r, "normal_regularization", [&](IO& s) {
    s.enumeration("method", p.normal_regularization.method, kRegMethod);
    s.number("epsilon", p.normal_regularization.epsilon);
    s.integer("max_iterations", p.normal_regularization.max_iterations);
    s.enumeration("pick", p.normal_regularization.pick, kPick);
    s.number("support_radius", p.normal_regularization.support_radius);
    s.number("plane_min_fraction", p.normal_regularization.plane_min_fraction);
    s.number("curvature_f", p.normal_regularization.curvature_f);
    s.number("curvature_radius", p.normal_regularization.curvature_radius);
    s.number("curvature_angle_deg", p.normal_regularization.curvature_angle_deg);
    s.boolean("refit_near_zone", p.normal_regularization.refit_near_zone);
    s.integer("refit_iterations", p.normal_regularization.refit_iterations);
    s.number("refit_angle_deg", p.normal_regularization.refit_angle_deg);
  });
  section(r, "refine_points", [&](IO& s) {
    s.enumeration("scope", p.refine_points.scope, kScope);
    s.number("angle_deg", p.refine_points.angle_deg);
    s.integer("max_iterations", p.refine_points.max_iterations);
    s.number("relative_tolerance", p.refine_points.relative_tolerance);
    s.integer("memory", p.refine_points.memory);
    s.integer("rings", p.refine_points.rings);
    s.boolean("free_normals", p.refine_points.free_normals);
    s.enumeration("solver", p.refine_points.solver, kRefineSolver);
    s.integer("gauss_newton_iterations", p.refine_points.gauss_newton_iterations);
    s.integer("cg_iterations", p.refine_points.cg_iterations);
    s.number("cg_tolerance", p.refine_points.cg_tolerance);
  });
  section(r, "edge_points", [&](IO& s) {
    s.number("mu", p.edge_points.mu);
    s.enumeration("solve", p.edge_points.solve, kEdgeSolve);
    s.number("truncation", p.edge_points.truncation);
    s.number("max_shift", p.edge_points.max_shift);
    s.integer("min_other_side", p.edge_points.min_other_side);
    s.number("other_side_angle_deg", p.edge_points.other_side_angle_deg);
    s.number("fill_gap_length", p.edge_points.fill_gap_length);
    s.number("fill_spacing", p.edge_points.fill_spacing);
    s.number("fill_angle_deg", p.edge_points.fill_angle_deg);
    s.number("fill_residual_factor", p.edge_points.fill_residual_factor);
    s.number("fill_residual_floor", p.edge_points.fill_residual_floor);
    s.number("fill_junction_lateral", p.edge_points.fill_junction_lateral);
  });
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
