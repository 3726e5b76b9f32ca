#include "baselines/normals.h"

#include "core/errors.h"
#include "core/stopwatch.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <tuple>
#include <vector>

namespace rfeps::baselines {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
// (position, normal, input index): mst_orient_normals reorders its range, the index maps back.
using Item = std::tuple<Point, Vector, int>;
using PointMap = CGAL::Nth_of_tuple_property_map<0, Item>;
using NormalMap = CGAL::Nth_of_tuple_property_map<1, Item>;
}  // namespace

void NormalParams::validate() const {
  if (k < 3) throw InvalidInputError("normals.k: must be >= 3, got " + std::to_string(k));
  if (orient_k < 3)
    throw InvalidInputError("normals.orient_k: must be >= 3, got " + std::to_string(orient_k));
}

NormalEstimator normal_estimator_from_string(const std::string& name) {
  if (name == "pca") return NormalEstimator::Pca;
  if (name == "jet") return NormalEstimator::Jet;
  throw InvalidInputError("normal estimator '" + name + "' is unknown; valid: pca, jet");
}

std::string to_string(NormalEstimator e) { return e == NormalEstimator::Pca ? "pca" : "jet"; }

NormalResult estimate_oriented_normals(const Points& P, const NormalParams& params,
                                       const std::string& what) {
  params.validate();
  const int need = std::max(params.k, params.orient_k) + 1;
  if (P.rows() < need)
    throw InvalidInputError(what + ": normal estimation needs at least " + std::to_string(need) +
                            " points, got " + std::to_string(P.rows()));
  if (!P.allFinite()) throw InvalidInputError(what + ": NaN or Inf in point coordinates");

  NormalResult out;
  Stopwatch sw;
  const Eigen::Index n = P.rows();
  std::vector<Item> items(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    items[static_cast<std::size_t>(i)] =
        Item(Point(P(i, 0), P(i, 1), P(i, 2)), Vector(0, 0, 0), static_cast<int>(i));

  const auto np = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
  const auto k = static_cast<unsigned int>(params.k);
  if (params.estimator == NormalEstimator::Pca)
    CGAL::pca_estimate_normals<CGAL::Sequential_tag>(items, k, np);
  else
    CGAL::jet_estimate_normals<CGAL::Sequential_tag>(items, k, np);

  // Hoppe et al.'s MST propagation; points after `first_unoriented` could not be reached.
  const auto first_unoriented =
      CGAL::mst_orient_normals(items, static_cast<unsigned int>(params.orient_k), np);
  out.unoriented = static_cast<std::size_t>(std::distance(first_unoriented, items.end()));

  out.N.resize(n, 3);
  for (const Item& it : items) {
    const Vector& v = std::get<1>(it);
    Eigen::Vector3d d(v.x(), v.y(), v.z());
    const double len = d.norm();
    if (len > 0) d /= len;
    out.N.row(std::get<2>(it)) = d.transpose();
  }

  if (params.make_outward) {
    // Divergence theorem: the surface integral of (x - c) . n over a closed outward-oriented
    // surface is 3 x volume > 0. Summed per point in index order (deterministic).
    const Eigen::RowVector3d c = P.colwise().mean();
    double s = 0;
    for (Eigen::Index i = 0; i < n; ++i) s += (P.row(i) - c).dot(out.N.row(i));
    if (s < 0) {
      out.N = -out.N;
      out.flipped = true;
    }
  }
  out.seconds = sw.seconds();
  return out;
}

}  // namespace rfeps::baselines
