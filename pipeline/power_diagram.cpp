// Step 7 (paper Sec. 3.4): restricted power diagram dual via CGAL's regular triangulation and an
// AABB tree over the base surface. CGAL headers stay in this file.
#include "pipeline/power_diagram.h"

#include "core/errors.h"
#include "core/stopwatch.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace rfeps::pipeline {

void PowerDiagramParams::validate() const {
  if (!(edge_weight >= 0.0) || !std::isfinite(edge_weight))
    throw InvalidInputError("power diagram parameters: edge_weight must be >= 0 (units of delta^2), got " +
                            std::to_string(edge_weight));
  if (!(other_weight >= 0.0) || !std::isfinite(other_weight))
    throw InvalidInputError("power diagram parameters: other_weight must be >= 0 (units of delta^2), got " +
                            std::to_string(other_weight));
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Vector = K::Vector_3;
using Triangle = K::Triangle_3;
using TriIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Regular_triangulation_cell_base_3<K>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using RT = CGAL::Regular_triangulation_3<K, Tds>;
using WPoint = RT::Weighted_point;

/// A dual facet found by one thread: input indices (oriented) and flags.
struct DualFace {
  std::array<int, 3> v;
  bool ray;
  bool multi;
  bool unoriented;
};

}  // namespace

RestrictedDual restricted_power_dual(const Points& P, const std::vector<std::uint8_t>& labels,
                                     const TriangleMesh& base, double delta,
                                     const PowerDiagramParams& params) {
  params.validate();
  if (!labels.empty() && static_cast<Eigen::Index>(labels.size()) != P.rows())
    throw InvalidInputError("restricted power diagram: " + std::to_string(labels.size()) +
                            " labels for " + std::to_string(P.rows()) + " points");
  if (P.rows() < 4)
    throw InvalidInputError("restricted power diagram: need at least 4 points, got " +
                            std::to_string(P.rows()));
  if (!(delta > 0) || !std::isfinite(delta))
    throw InvalidInputError("restricted power diagram: delta must be positive, got " + std::to_string(delta));
  if (!P.allFinite()) throw InvalidInputError("restricted power diagram: NaN or Inf in the points");
  base.validate("restricted power diagram base surface");

  RestrictedDual out;
  const auto n = static_cast<std::size_t>(P.rows());

  // --- Projection onto the base surface (exact closest point on the triangles).
  Stopwatch sw;
  std::vector<Triangle> tris;
  tris.reserve(static_cast<std::size_t>(base.F.rows()));
  for (Eigen::Index f = 0; f < base.F.rows(); ++f) {
    const auto& V = base.V;
    const Point a(V(base.F(f, 0), 0), V(base.F(f, 0), 1), V(base.F(f, 0), 2));
    const Point b(V(base.F(f, 1), 0), V(base.F(f, 1), 1), V(base.F(f, 1), 2));
    const Point c(V(base.F(f, 2), 0), V(base.F(f, 2), 1), V(base.F(f, 2), 2));
    if (CGAL::collinear(a, b, c)) continue;  // degenerate base triangles carry no surface
    tris.emplace_back(a, b, c);
  }
  if (tris.empty()) throw InvalidInputError("restricted power diagram: the base surface has no non-degenerate face");
  Tree tree(tris.cbegin(), tris.cend());
  tree.build();
  tree.accelerate_distance_queries();
  std::vector<Vector> unit_normal(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const Vector nv = CGAL::normal(tris[t][0], tris[t][1], tris[t][2]);
    unit_normal[t] = nv / std::sqrt(nv.squared_length());
  }

  out.projected.resize(P.rows(), 3);
  std::vector<std::pair<WPoint, int>> wpts(n);
  const double w_edge = params.edge_weight * delta * delta;
  const double w_other = params.other_weight * delta * delta;
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
    const Point q(P(i, 0), P(i, 1), P(i, 2));
    const Point c = tree.closest_point(q);
    out.projected.row(i) << c.x(), c.y(), c.z();
    const bool edge = !labels.empty() && labels[static_cast<std::size_t>(i)] == 2;
    wpts[static_cast<std::size_t>(i)] = {WPoint(c, edge ? w_edge : w_other), static_cast<int>(i)};
  }
  out.seconds_projection = sw.seconds();

  // --- Regular (weighted Delaunay) triangulation of the projected points.
  sw.restart();
  RT rt;
  rt.insert(wpts.begin(), wpts.end());
  wpts.clear();
  wpts.shrink_to_fit();
  out.triangulation_dimension = rt.dimension();
  out.hidden_points = static_cast<int>(n - rt.number_of_vertices());
  if (rt.dimension() < 3)
    throw InvalidInputError("restricted power diagram: the projected points span only " +
                            std::to_string(rt.dimension()) +
                            " dimension(s) (coplanar or collinear); no closed surface can be built");
  std::vector<RT::Cell_handle> cells;
  cells.reserve(rt.number_of_finite_cells());
  for (auto c : rt.all_cell_handles()) c->info() = -1;
  for (auto c : rt.finite_cell_handles()) {
    c->info() = static_cast<int>(cells.size());
    cells.push_back(c);
  }
  out.seconds_triangulation = sw.seconds();

  // --- Restricted dual: a facet is kept iff its dual power edge meets the base surface.
  sw.restart();
  const auto nc = static_cast<std::ptrdiff_t>(cells.size());
  std::vector<Point> centre(cells.size());
  const auto wcc = rt.geom_traits().construct_weighted_circumcenter_3_object();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < nc; ++c) {
    const auto& ch = cells[static_cast<std::size_t>(c)];
    centre[static_cast<std::size_t>(c)] =
        wcc(ch->vertex(0)->point(), ch->vertex(1)->point(), ch->vertex(2)->point(), ch->vertex(3)->point());
  }

  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<DualFace>> found(static_cast<std::size_t>(nthreads));
#pragma omp parallel
  {
    std::vector<DualFace>& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
    std::vector<Tree::Primitive_id> hits;
    std::vector<std::pair<double, std::size_t>> ts;
#pragma omp for schedule(static)
    for (std::ptrdiff_t c = 0; c < nc; ++c) {
      const auto& ch = cells[static_cast<std::size_t>(c)];
      for (int i = 0; i < 4; ++i) {
        const auto nb = ch->neighbor(i);
        const bool ray = rt.is_infinite(nb);
        if (!ray && nb->info() < c) continue;  // each interior facet once, from its lower cell
        const auto va = ch->vertex((i + 1) & 3), vb = ch->vertex((i + 2) & 3), vc = ch->vertex((i + 3) & 3);
        const Point& a = va->point().point();
        const Point& b = vb->point().point();
        const Point& cc = vc->point().point();
        const Point& p0 = centre[static_cast<std::size_t>(c)];
        Vector dir;
        hits.clear();
        if (ray) {
          // Outward facet normal: away from the cell's fourth vertex.
          Vector nrm = CGAL::cross_product(b - a, cc - a);
          if (nrm * (ch->vertex(i)->point().point() - a) > 0) nrm = -nrm;
          if (nrm == CGAL::NULL_VECTOR) continue;
          nrm = nrm / std::sqrt(nrm.squared_length());
          const K::Ray_3 r(p0, nrm);
          if (!tree.do_intersect(r)) continue;
          tree.all_intersected_primitives(r, std::back_inserter(hits));
          dir = nrm;
        } else {
          const Point& p1 = centre[static_cast<std::size_t>(nb->info())];
          if (p0 == p1) continue;  // co-spherical: the dual edge is a point (measure zero)
          const K::Segment_3 s(p0, p1);
          if (!tree.do_intersect(s)) continue;
          tree.all_intersected_primitives(s, std::back_inserter(hits));
          dir = p1 - p0;
        }
        if (hits.empty()) continue;
        // Crossing parameters along the dual edge; hits at a shared base edge/vertex coincide.
        ts.clear();
        for (const auto& h : hits) {
          const std::size_t t = static_cast<std::size_t>(h - tris.cbegin());
          const Vector& nv = unit_normal[t];
          const double den = nv * dir;
          const double tp = std::abs(den) > 0 ? (nv * (tris[t][0] - p0)) / den : 0.0;
          ts.emplace_back(tp, t);
        }
        std::sort(ts.begin(), ts.end());
        int crossings = 1;
        const double tol = 1e-9;  // parameter units: segment length, or unit length for rays
        for (std::size_t k = 1; k < ts.size(); ++k)
          if (ts[k].first - ts[k - 1].first > tol) ++crossings;
        // Orientation from the crossing closest to the facet (the relevant local sheet).
        const Point g = CGAL::centroid(a, b, cc);
        std::size_t best = ts[0].second;
        double bestd = std::numeric_limits<double>::infinity();
        for (const auto& [tp, t] : ts) {
          const Point x = p0 + tp * dir;
          const double d = CGAL::squared_distance(x, g);
          if (d < bestd) {
            bestd = d;
            best = t;
          }
        }
        const Vector& nb_normal = unit_normal[best];
        DualFace df{{va->info(), vb->info(), vc->info()}, ray, crossings > 1, false};
        const auto o = CGAL::orientation(a, b, cc, a + nb_normal);
        if (o == CGAL::NEGATIVE) {
          std::swap(df.v[1], df.v[2]);
        } else if (o == CGAL::COPLANAR) {
          df.unoriented = true;
          if (CGAL::cross_product(b - a, cc - a) * nb_normal < 0) std::swap(df.v[1], df.v[2]);
        }
        mine.push_back(df);
      }
    }
  }
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  out.F.resize(static_cast<Eigen::Index>(total), 3);
  Eigen::Index k = 0;
  for (const auto& f : found)  // thread order = cell order (static schedule): thread-count independent
    for (const auto& df : f) {
      out.F.row(k++) << df.v[0], df.v[1], df.v[2];
      out.ray_facets += df.ray ? 1 : 0;
      out.multi_hit_facets += df.multi ? 1 : 0;
      out.unoriented_facets += df.unoriented ? 1 : 0;
    }
  out.dual_facets = static_cast<int>(total);
  out.seconds_dual = sw.seconds();
  return out;
}

}  // namespace rfeps::pipeline
