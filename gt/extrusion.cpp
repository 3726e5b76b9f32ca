#include "gt/extrusion.h"

#include "core/errors.h"
#include "gt/features.h"

#include <Eigen/Geometry>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace rfeps::gt {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Constraints must not cross or touch: such a profile is a design error, not something to fix.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;

using Vec2 = Eigen::Vector2d;
using Edge = std::pair<int, int>;  // directed edge between 2D point ids

constexpr double kPi = 3.14159265358979323846;

double signed_area(const ProfileLoop& L) {
  double a = 0;
  const std::size_t n = L.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = L.points[i];
    const Vec2& q = L.points[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// Even-odd crossing test (points exactly on the loop are not expected here).
bool inside_loop(const Vec2& p, const ProfileLoop& L) {
  bool in = false;
  const std::size_t n = L.points.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = L.points[i];
    const Vec2& b = L.points[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool inside_layer(const Vec2& p, const ExtrusionLayer& layer) {
  bool in = false;
  for (const auto& L : layer.loops)
    if (inside_loop(p, L)) in = !in;
  return in;
}

void validate_loop(const ProfileLoop& L, const std::string& what) {
  if (L.points.size() < 3) throw InvalidInputError(what + ": a loop needs at least 3 points");
  if (L.corner.size() != L.points.size())
    throw InvalidInputError(what + ": " + std::to_string(L.corner.size()) + " corner flags for " +
                            std::to_string(L.points.size()) + " points");
  for (std::size_t i = 0; i < L.points.size(); ++i) {
    if (!L.points[i].allFinite()) throw InvalidInputError(what + ": NaN or Inf coordinate");
    if (L.points[i] == L.points[(i + 1) % L.points.size()])
      throw InvalidInputError(what + ": repeated consecutive point " + std::to_string(i));
  }
  if (!(std::abs(signed_area(L)) > 0)) throw InvalidInputError(what + ": loop has zero area");
}

// Outer loops counter-clockwise, holes clockwise (by nesting depth), so that the solid is on the
// left of every directed edge.
void orient_loops(ExtrusionLayer& layer) {
  const std::size_t n = layer.loops.size();
  std::vector<bool> flip(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    int depth = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && inside_loop(layer.loops[i].points[0], layer.loops[j])) ++depth;
    const bool want_ccw = depth % 2 == 0;
    flip[i] = (signed_area(layer.loops[i]) > 0) != want_ccw;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (flip[i]) {
      std::reverse(layer.loops[i].points.begin(), layer.loops[i].points.end());
      std::vector<bool> c(layer.loops[i].corner.rbegin(), layer.loops[i].corner.rend());
      layer.loops[i].corner = c;
    }
}

// Parameter t in (0,1) of p on segment ab when p lies strictly inside it, else -1.
double on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  if (p == a || p == b) return -1;
  const Vec2 d = b - a;
  const double L2 = d.squaredNorm();
  const double t = (p - a).dot(d) / L2;
  if (!(t > 0 && t < 1)) return -1;
  const Vec2 e = p - a;
  const double cross = d.x() * e.y() - d.y() * e.x();
  if (std::abs(cross) > 1e-12 * L2) return -1;
  return t;
}

// Inserts the points `pts` that lie inside an edge of `layer` (as non-corner vertices).
bool insert_t_junctions(ExtrusionLayer& layer, const std::vector<Vec2>& pts) {
  bool changed = false;
  for (auto& L : layer.loops) {
    ProfileLoop out;
    const std::size_t n = L.points.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& a = L.points[i];
      const Vec2& b = L.points[(i + 1) % n];
      out.points.push_back(a);
      out.corner.push_back(L.corner[i]);
      std::vector<std::pair<double, Vec2>> hits;
      for (const auto& p : pts) {
        const double t = on_segment(p, a, b);
        if (t > 0) hits.push_back({t, p});
      }
      std::sort(hits.begin(), hits.end(),
                [](const auto& x, const auto& y) { return x.first < y.first; });
      for (std::size_t h = 0; h < hits.size(); ++h) {
        if (h > 0 && hits[h].second == hits[h - 1].second) continue;
        out.points.push_back(hits[h].second);
        out.corner.push_back(false);
        changed = true;
      }
    }
    L = std::move(out);
  }
  return changed;
}

std::vector<Vec2> layer_points(const ExtrusionLayer& layer) {
  std::vector<Vec2> pts;
  for (const auto& L : layer.loops) pts.insert(pts.end(), L.points.begin(), L.points.end());
  return pts;
}

}  // namespace

ProfileLoop polygon_loop(const std::vector<Eigen::Vector2d>& points) {
  ProfileLoop L;
  L.points = points;
  L.corner.assign(points.size(), true);
  return L;
}

ProfileLoop circle_loop(const Eigen::Vector2d& center, double radius, int segments) {
  if (!(radius > 0) || segments < 3)
    throw InvalidInputError("circle_loop: radius must be > 0 and segments >= 3");
  ProfileLoop L;
  for (int k = 0; k < segments; ++k) {
    const double t = 2 * kPi * k / segments;
    L.points.push_back(center + radius * Vec2(std::cos(t), std::sin(t)));
  }
  L.corner.assign(L.points.size(), false);
  return L;
}

ShapeModel extrude_layers(const std::string& name, std::vector<ExtrusionLayer> layers, int genus) {
  const std::string what = "extrude_layers(" + name + ")";
  if (layers.empty()) throw InvalidInputError(what + ": no layers");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string lw = what + ": layer " + std::to_string(i);
    if (!(layers[i].z_lo < layers[i].z_hi)) throw InvalidInputError(lw + ": z_lo must be < z_hi");
    if (i > 0 && layers[i].z_lo != layers[i - 1].z_hi)
      throw InvalidInputError(lw + ": z_lo must equal the z_hi of the layer below");
    if (layers[i].loops.empty()) throw InvalidInputError(lw + ": no loops");
    for (const auto& L : layers[i].loops) validate_loop(L, lw);
    orient_loops(layers[i]);
  }
  const std::size_t nl = layers.size();
  // Match shared walls: a point of an adjacent layer on an edge becomes a vertex of that edge.
  // Insertions propagate through the stack, hence the fixed-point iteration.
  for (int pass = 0;; ++pass) {
    if (pass > static_cast<int>(2 * nl + 2))
      throw InvalidInputError(what + ": T-junction matching did not converge");
    bool changed = false;
    for (std::size_t i = 0; i < nl; ++i) {
      std::vector<Vec2> pts;
      if (i > 0) pts = layer_points(layers[i - 1]);
      if (i + 1 < nl) {
        const auto up = layer_points(layers[i + 1]);
        pts.insert(pts.end(), up.begin(), up.end());
      }
      changed = insert_t_junctions(layers[i], pts) || changed;
    }
    if (!changed) break;
  }

  // 2D point ids (exact coordinates) and 3D vertices (point id, level).
  std::map<std::pair<double, double>, int> pid_of;
  std::vector<Vec2> pts2;
  auto pid = [&](const Vec2& p) {
    auto [it, inserted] = pid_of.emplace(std::make_pair(p.x(), p.y()), static_cast<int>(pts2.size()));
    if (inserted) pts2.push_back(p);
    return it->second;
  };
  std::vector<double> z(nl + 1);
  z[0] = layers[0].z_lo;
  for (std::size_t i = 0; i < nl; ++i) z[i + 1] = layers[i].z_hi;
  std::map<std::pair<int, int>, int> vid_of;
  std::vector<Eigen::Vector3d> V;
  auto vid = [&](int p, std::size_t level) {
    auto [it, inserted] = vid_of.emplace(std::make_pair(p, static_cast<int>(level)), static_cast<int>(V.size()));
    if (inserted) V.emplace_back(pts2[static_cast<std::size_t>(p)].x(), pts2[static_cast<std::size_t>(p)].y(), z[level]);
    return it->second;
  };
  std::vector<std::array<int, 3>> F;
  std::vector<std::array<int, 2>> feature_edges;

  // Directed edges per layer; walls.
  std::vector<std::set<Edge>> edges(nl);
  for (std::size_t i = 0; i < nl; ++i) {
    for (const auto& L : layers[i].loops) {
      const std::size_t n = L.points.size();
      for (std::size_t j = 0; j < n; ++j) {
        const int a = pid(L.points[j]), b = pid(L.points[(j + 1) % n]);
        if (!edges[i].insert({a, b}).second || edges[i].count({b, a}))
          throw InvalidInputError(what + ": loops of layer " + std::to_string(i) + " touch");
        const int v00 = vid(a, i), v10 = vid(b, i), v11 = vid(b, i + 1), v01 = vid(a, i + 1);
        F.push_back({v00, v10, v11});
        F.push_back({v00, v11, v01});
        if (L.corner[j]) feature_edges.push_back({v00, v01});
      }
    }
  }

  // Horizontal faces at each level: where exactly one of the layers below/above is solid.
  for (std::size_t k = 0; k <= nl; ++k) {
    const ExtrusionLayer* below = k > 0 ? &layers[k - 1] : nullptr;
    const ExtrusionLayer* above = k < nl ? &layers[k] : nullptr;
    static const std::set<Edge> none;
    const std::set<Edge>& eb = below ? edges[k - 1] : none;
    const std::set<Edge>& ea = above ? edges[k] : none;
    std::vector<Edge> constraints;
    for (const Edge& e : eb) {
      if (ea.count(e)) continue;  // shared wall, the walls join without a horizontal face
      if (ea.count({e.second, e.first}))
        throw InvalidInputError(what + ": an edge at z = " + std::to_string(z[k]) +
                                " bounds the solid on opposite sides below and above "
                                "(non-manifold)");
      constraints.push_back(e);
    }
    for (const Edge& e : ea)
      if (!eb.count(e)) constraints.push_back(e);
    if (constraints.empty()) continue;

    Cdt cdt;
    std::map<int, Cdt::Vertex_handle> vh;
    auto handle = [&](int p) {
      auto it = vh.find(p);
      if (it != vh.end()) return it->second;
      const Vec2& q = pts2[static_cast<std::size_t>(p)];
      Cdt::Vertex_handle h = cdt.insert(K::Point_2(q.x(), q.y()));
      h->info() = p;
      vh.emplace(p, h);
      return h;
    };
    try {
      for (const Edge& e : constraints) cdt.insert_constraint(handle(e.first), handle(e.second));
    } catch (const Cdt::Intersection_of_constraints_exception&) {
      throw InvalidInputError(what + ": profile loops cross or touch at z = " + std::to_string(z[k]));
    }
    if (cdt.number_of_vertices() != vh.size())
      throw InvalidInputError(what + ": coincident profile points at z = " + std::to_string(z[k]));
    for (auto f : cdt.finite_face_handles()) {
      const int p0 = f->vertex(0)->info(), p1 = f->vertex(1)->info(), p2 = f->vertex(2)->info();
      const Vec2 c = (pts2[static_cast<std::size_t>(p0)] + pts2[static_cast<std::size_t>(p1)] +
                      pts2[static_cast<std::size_t>(p2)]) / 3.0;
      const bool in_below = below && inside_layer(c, *below);
      const bool in_above = above && inside_layer(c, *above);
      if (in_below == in_above) continue;
      // CGAL faces are counter-clockwise seen from +z: keep them where the solid is below.
      if (in_below)
        F.push_back({vid(p0, k), vid(p1, k), vid(p2, k)});
      else
        F.push_back({vid(p0, k), vid(p2, k), vid(p1, k)});
    }
    for (const Edge& e : constraints) feature_edges.push_back({vid(e.first, k), vid(e.second, k)});
  }

  ShapeModel m;
  m.name = name;
  m.genus = genus;
  m.mesh.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.mesh.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i)
    for (int c = 0; c < 3; ++c) m.mesh.F(static_cast<Eigen::Index>(i), c) = F[i][static_cast<std::size_t>(c)];
  m.features = chain_edges(m.mesh.V, feature_edges);
  return m;
}

}  // namespace rfeps::gt
