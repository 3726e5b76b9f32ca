#include "config/reconstruction_json.h"

#include "config/object_io.h"
#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace rfeps::config {

namespace {

using detail::ObjectReader;
using detail::ObjectWriter;
using detail::section;
using detail::validated;
using nlohmann::json;

const std::vector<std::pair<std::string, pipeline::PoissonBackend>> kBackend = {
    {"open3d", pipeline::PoissonBackend::Open3DScreened}, {"cgal", pipeline::PoissonBackend::CgalDelaunay}};

const std::vector<std::pair<std::string, pipeline::SheetFallbackParams::Mode>> kSheetFallback = {
    {"auto", pipeline::SheetFallbackParams::Mode::Auto}, {"off", pipeline::SheetFallbackParams::Mode::Off}};

// Every key of the reconstruction section, once: read by ObjectReader, written by ObjectWriter.
template <class IO>
void visit(IO& r, pipeline::ReconstructionParams& p) {
  r.number("delta", p.delta);
  section(r, "base_surface", [&](IO& s) {
    s.enumeration("backend", p.base.backend, kBackend);
    s.integer("depth", p.base.depth);
    s.number("scale", p.base.scale);
    s.boolean("linear_fit", p.base.linear_fit);
    s.number("density_trim_quantile", p.base.density_trim_quantile);
    s.boolean("keep_largest_component", p.base.keep_largest_component);
    s.number("min_component_area_fraction", p.base.min_component_area_fraction);
    s.integer("threads", p.base.threads);
    s.number("thin_width", p.base.thin_width);
    s.number("cgal_angle_deg", p.base.cgal_angle_deg);
    s.number("cgal_radius", p.base.cgal_radius);
    s.number("cgal_distance", p.base.cgal_distance);
  });
  section(r, "power_diagram", [&](IO& s) {
    s.number("edge_weight", p.power.edge_weight);
    s.number("other_weight", p.power.other_weight);
  });
  section(r, "repair", [&](IO& s) {
    s.integer("max_rounds", p.repair.max_rounds);
    s.number("min_component_fraction", p.repair.min_component_fraction);
    s.boolean("fill_holes", p.repair.fill_holes);
    s.integer("max_cubic_loop_edges", p.repair.max_cubic_loop_edges);
    s.boolean("long_loops_delaunay_first", p.repair.long_loops_delaunay_first);
  });
  section(r, "sheet_fallback", [&](IO& s) {
    s.enumeration("mode", p.sheet_fallback.mode, kSheetFallback);
    s.number("noise_ratio", p.sheet_fallback.noise_ratio);
  });
  section(r, "feature_lines", [&](IO& s) {
    s.number("dihedral_min_deg", p.features.dihedral_min_deg);
    s.number("dihedral_max_deg", p.features.dihedral_max_deg);
  });
}

}  // namespace

pipeline::ReconstructionParams reconstruction_params_from_json(const json& j, const std::string& path) {
  pipeline::ReconstructionParams p;
  ObjectReader r(j, path);
  visit(r, p);
  r.finish();
  validated(p, path);
  return p;
}

json reconstruction_params_to_json(const pipeline::ReconstructionParams& p) {
  ObjectWriter w;
  pipeline::ReconstructionParams q = p;
  visit(w, q);
  return std::move(w.value());
}

}  // namespace rfeps::config
