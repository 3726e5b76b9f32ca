#include "baselines/ear.h"

#include "core/errors.h"
#include "core/spacing.h"
#include "core/stopwatch.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/bilateral_smooth_point_set.h>
#include <CGAL/edge_aware_upsample_point_set.h>
#include <CGAL/property_map.h>

#include <cmath>
#include <iterator>
#include <utility>
#include <vector>

namespace rfeps::baselines {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using PointVectorPair = std::pair<Point, Vector>;

void check_angle(double a, const char* name) {
  if (!(a >= 0 && a <= 90))
    throw InvalidInputError(std::string("ear.") + name + ": must be in [0, 90] degrees, got " +
                            std::to_string(a));
}
}  // namespace

void EarParams::validate() const {
  normals.validate();
  if (smooth_iterations < 0)
    throw InvalidInputError("ear.smooth_iterations: must be >= 0, got " +
                            std::to_string(smooth_iterations));
  if (smooth_k < 2)
    throw InvalidInputError("ear.smooth_k: must be >= 2, got " + std::to_string(smooth_k));
  check_angle(smooth_sharpness_angle, "smooth_sharpness_angle");
  check_angle(sharpness_angle, "sharpness_angle");
  if (!(smooth_radius >= 0) || !std::isfinite(smooth_radius))
    throw InvalidInputError("ear.smooth_radius: must be finite and >= 0, got " +
                            std::to_string(smooth_radius));
  if (!(edge_sensitivity >= 0 && edge_sensitivity <= 1))
    throw InvalidInputError("ear.edge_sensitivity: must be in [0, 1], got " +
                            std::to_string(edge_sensitivity));
  if (!(neighbor_radius > 0) || !std::isfinite(neighbor_radius))
    throw InvalidInputError("ear.neighbor_radius: must be finite and > 0, got " +
                            std::to_string(neighbor_radius));
  if (!(upsample_ratio > 1) || !std::isfinite(upsample_ratio) || upsample_ratio > 64)
    throw InvalidInputError("ear.upsample_ratio: must be in (1, 64], got " +
                            std::to_string(upsample_ratio));
}

EarResult ear_consolidate(const PointCloud& in, const EarParams& params) {
  params.validate();
  in.validate("ear input");
  const Eigen::Index n = in.size();
  const int need = std::max({params.smooth_k, params.normals.k, params.normals.orient_k, 6}) + 1;
  if (n < need)
    throw InvalidInputError("ear input: needs at least " + std::to_string(need) +
                            " points for its neighbourhoods, got " + std::to_string(n));
  if (params.use_input_normals && !in.has_normals())
    throw InvalidInputError("ear input: use_input_normals is set but the cloud has no normals");

  EarResult out;
  Stopwatch sw;
  out.delta = average_spacing(in.P);
  Points N = params.use_input_normals ? in.N
                                      : estimate_oriented_normals(in.P, params.normals, "ear input").N;

  std::vector<PointVectorPair> pts(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    pts[static_cast<std::size_t>(i)] = {Point(in.P(i, 0), in.P(i, 1), in.P(i, 2)),
                                        Vector(N(i, 0), N(i, 1), N(i, 2))};
  const auto maps = CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointVectorPair>())
                        .normal_map(CGAL::Second_of_pair_property_map<PointVectorPair>());

  // EAR Sec. 4: bilateral projection (moves points and normals).
  for (int it = 0; it < params.smooth_iterations; ++it)
    CGAL::bilateral_smooth_point_set<CGAL::Sequential_tag>(
        pts, static_cast<unsigned int>(params.smooth_k),
        maps.sharpness_angle(params.smooth_sharpness_angle)
            .neighbor_radius(params.smooth_radius * out.delta));

  // EAR Sec. 5: edge-aware upsampling; CGAL appends only the new points to the output.
  const auto target = static_cast<std::size_t>(std::llround(params.upsample_ratio * double(n)));
  std::vector<PointVectorPair> added;
  if (target > pts.size())
    CGAL::edge_aware_upsample_point_set<CGAL::Sequential_tag>(
        pts, std::back_inserter(added),
        maps.sharpness_angle(params.sharpness_angle)
            .edge_sensitivity(params.edge_sensitivity)
            .neighbor_radius(params.neighbor_radius * out.delta)
            .number_of_output_points(target));

  const std::size_t total = pts.size() + added.size();
  out.cloud.P.resize(static_cast<Eigen::Index>(total), 3);
  out.cloud.N.resize(static_cast<Eigen::Index>(total), 3);
  Eigen::Index r = 0;
  for (const auto* set : {&pts, &added})
    for (const auto& pv : *set) {
      out.cloud.P.row(r) << pv.first.x(), pv.first.y(), pv.first.z();
      Eigen::Vector3d d(pv.second.x(), pv.second.y(), pv.second.z());
      const double len = d.norm();
      out.cloud.N.row(r) = (len > 0 ? Eigen::Vector3d(d / len) : d).transpose();
      ++r;
    }
  out.seconds = sw.seconds();
  return out;
}

}  // namespace rfeps::baselines
