// Repair of the restricted dual (see mesh_repair.h for the method). CGAL headers stay here.
#include "pipeline/mesh_repair.h"

#include "core/errors.h"
#include "core/log.h"
#include "pipeline/mesh_check.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <queue>
#include <tuple>
#include <string>
#include <unordered_map>
#include <vector>

namespace rfeps::pipeline {

void RepairParams::validate() const {
  if (max_rounds < 1 || max_rounds > 100)
    throw InvalidInputError("repair parameters: max_rounds must be in [1, 100], got " + std::to_string(max_rounds));
  if (!(min_component_fraction >= 0.0 && min_component_fraction < 1.0))
    throw InvalidInputError("repair parameters: min_component_fraction must be in [0, 1), got " +
                            std::to_string(min_component_fraction));
  if (max_cubic_loop_edges < -1 || (max_cubic_loop_edges >= 0 && max_cubic_loop_edges < 3))
    throw InvalidInputError("repair parameters: max_cubic_loop_edges must be -1 (no limit) or at least 3, got " +
                            std::to_string(max_cubic_loop_edges));
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Face = std::array<int, 3>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

K::Point_3 point(const Points& V, int i) { return {V(i, 0), V(i, 1), V(i, 2)}; }

bool degenerate(const Points& V, const Face& f) {
  if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) return true;
  return CGAL::collinear(point(V, f[0]), point(V, f[1]), point(V, f[2]));
}

void compact(std::vector<Face>& F, std::vector<char>& dead) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < F.size(); ++i)
    if (!dead[i]) F[k++] = F[i];
  F.resize(k);
  dead.assign(k, 0);
}

/// Step 0: a face whose three (distinct) vertices are exactly collinear, b strictly between a and
/// c, is removed together with the face (a, c, d) across its longest edge, which is replaced by
/// (a, b, d) and (b, c, d): the surface stays closed and manifold, no vertex moves, and the
/// zero-area sliver disappears. Skipped when (b, d) is already an edge or the orientation around
/// (a, c) is not consistent; such faces are then removed by step 1.
void flip_degenerate_faces(const Points& V, std::vector<Face>& F, RepairStats& st) {
  std::vector<std::size_t> bad;
  for (std::size_t i = 0; i < F.size(); ++i) {
    const Face& f = F[i];
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2] && degenerate(V, f)) bad.push_back(i);
  }
  if (bad.empty()) return;
  std::unordered_map<std::uint64_t, std::vector<int>> edge_faces;
  edge_faces.reserve(F.size() * 3);
  for (std::size_t i = 0; i < F.size(); ++i)
    for (int c = 0; c < 3; ++c)
      edge_faces[edge_key(F[i][static_cast<std::size_t>(c)], F[i][static_cast<std::size_t>((c + 1) % 3)])].push_back(static_cast<int>(i));
  auto unlink = [&](int fi) {
    for (int c = 0; c < 3; ++c) {
      auto& l = edge_faces[edge_key(F[static_cast<std::size_t>(fi)][static_cast<std::size_t>(c)],
                                    F[static_cast<std::size_t>(fi)][static_cast<std::size_t>((c + 1) % 3)])];
      l.erase(std::remove(l.begin(), l.end(), fi), l.end());
    }
  };
  auto link = [&](int fi) {
    for (int c = 0; c < 3; ++c)
      edge_faces[edge_key(F[static_cast<std::size_t>(fi)][static_cast<std::size_t>(c)],
                          F[static_cast<std::size_t>(fi)][static_cast<std::size_t>((c + 1) % 3)])].push_back(fi);
  };
  for (std::size_t bi : bad) {
    const Face f = F[bi];
    if (!degenerate(V, f)) continue;  // changed by an earlier flip
    // Rotate so that the middle vertex b comes second: (a, b, c) with edge c->a the longest.
    int m = 0;
    double best = -1;
    for (int k = 0; k < 3; ++k) {
      const double l = (V.row(f[static_cast<std::size_t>((k + 2) % 3)]) - V.row(f[static_cast<std::size_t>(k)])).squaredNorm();
      if (l > best) {  // edge from f[k+2] to f[k], opposite f[k+1]
        best = l;
        m = k;
      }
    }
    const int a = f[static_cast<std::size_t>(m)], b = f[static_cast<std::size_t>((m + 1) % 3)],
              c = f[static_cast<std::size_t>((m + 2) % 3)];
    const auto& across = edge_faces[edge_key(a, c)];
    if (across.size() != 2) continue;
    const int other = across[0] == static_cast<int>(bi) ? across[1] : across[0];
    const Face g = F[static_cast<std::size_t>(other)];
    int d = -1;
    for (int k = 0; k < 3; ++k)  // g must traverse a -> c (opposite to c -> a in f)
      if (g[static_cast<std::size_t>(k)] == a && g[static_cast<std::size_t>((k + 1) % 3)] == c) d = g[static_cast<std::size_t>((k + 2) % 3)];
    if (d < 0 || d == b) continue;
    {
      auto it = edge_faces.find(edge_key(b, d));
      if (it != edge_faces.end() && !it->second.empty()) continue;
    }
    const Face n1 = {a, b, d}, n2 = {b, c, d};
    if (degenerate(V, n1) || degenerate(V, n2)) continue;
    unlink(static_cast<int>(bi));
    unlink(other);
    F[bi] = n1;
    F[static_cast<std::size_t>(other)] = n2;
    link(static_cast<int>(bi));
    link(other);
    ++st.degenerate_faces_flipped;
  }
}

/// Steps 1-2 of the method: returns true when anything was removed.
bool remove_bad_faces(const Points& V, std::vector<Face>& F, RepairStats& st, int& boundary_edges) {
  bool any = false;
  std::vector<char> dead(F.size(), 0);
  for (std::size_t i = 0; i < F.size(); ++i)
    if (degenerate(V, F[i])) {
      dead[i] = 1;
      ++st.degenerate_faces_removed;
    }
  {
    std::vector<std::pair<Face, std::size_t>> s;
    for (std::size_t i = 0; i < F.size(); ++i)
      if (!dead[i]) {
        Face t = F[i];
        std::sort(t.begin(), t.end());
        s.emplace_back(t, i);
      }
    std::sort(s.begin(), s.end());
    for (std::size_t i = 0; i < s.size();) {
      std::size_t j = i + 1;
      while (j < s.size() && s[j].first == s[i].first) ++j;
      if (j - i > 1)
        for (std::size_t k = i; k < j; ++k) {
          dead[s[k].second] = 1;
          ++st.duplicate_faces_removed;
        }
      i = j;
    }
  }
  any = std::find(dead.begin(), dead.end(), 1) != dead.end();
  compact(F, dead);

  // Passes after the first look only where faces were removed since: an edge's faces change only
  // when a face holding both its ends goes, a vertex's link only when one of its faces goes.
  // Vertices touched since the last edge pass / vertex pass (all at first).
  std::vector<char> dirty_e, dirty_v;
  bool first_edge_pass = true, first_vertex_pass = true;
  // The faces holding a and b, and of them those with the directed edge a -> b.
  const auto edge_faces = [&F](const VertexFaces& vf, int a, int b, int& count, int& same) {
    count = same = 0;
    for (const int* g = vf.begin(a); g != vf.end(a); ++g) {
      const Face& h = F[static_cast<std::size_t>(*g)];
      for (int d = 0; d < 3; ++d)
        if (h[static_cast<std::size_t>(d)] == b) {
          ++count;
          same += h[static_cast<std::size_t>((d + 2) % 3)] == a;
        }
    }
  };
  // Removes the faces marked in `dead`: boundary_edges follows the edges of the removed faces,
  // and their vertices become dirty.
  const auto remove_marked = [&](const VertexFaces& vf) {
    std::vector<std::uint64_t> keys;
    for (std::size_t i = 0; i < F.size(); ++i)
      if (dead[i])
        for (int c = 0; c < 3; ++c) {
          const int a = F[i][static_cast<std::size_t>(c)], b = F[i][static_cast<std::size_t>((c + 1) % 3)];
          keys.push_back(edge_key(a, b));
          dirty_e[static_cast<std::size_t>(a)] = dirty_v[static_cast<std::size_t>(a)] = 1;
        }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    for (const std::uint64_t k : keys) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
      int before = 0, gone = 0;  // faces holding a and b, and those of them removed now
      for (const int* g = vf.begin(a); g != vf.end(a); ++g) {
        const Face& h = F[static_cast<std::size_t>(*g)];
        if (h[0] == b || h[1] == b || h[2] == b) {
          ++before;
          gone += dead[static_cast<std::size_t>(*g)];
        }
      }
      boundary_edges += (before - gone == 1) - (before == 1);
    }
    compact(F, dead);
  };
  for (;;) {
    bool changed = false;
    const VertexFaces vf(F);  // every face has three distinct vertices here
    if (dirty_e.empty()) {
      dirty_e.assign(vf.vertices(), 1);
      dirty_v.assign(vf.vertices(), 1);
    }
    const auto nf = static_cast<std::ptrdiff_t>(F.size());
    // Edges with > 2 faces, or 2 faces in the same direction. Per face, the status of its edges
    // from the faces of their first vertex; a face goes with its bad edge of the smallest key (the
    // order of the sorted half-edge list this replaced: the same faces and the same counts).
    enum : char { kKeep = 0, kNonmanifold = 1, kInconsistent = 2 };
    std::vector<char> why(F.size(), kKeep);
    int boundary = 0;
#pragma omp parallel for schedule(static) reduction(+ : boundary)
    for (std::ptrdiff_t fi = 0; fi < nf; ++fi) {
      const Face& f = F[static_cast<std::size_t>(fi)];
      if (!first_edge_pass && dirty_e[static_cast<std::size_t>(f[0])] + dirty_e[static_cast<std::size_t>(f[1])] +
                                      dirty_e[static_cast<std::size_t>(f[2])] < 2)
        continue;
      std::uint64_t best = ~std::uint64_t{0};
      for (int c = 0; c < 3; ++c) {
        const int a = f[static_cast<std::size_t>(c)], b = f[static_cast<std::size_t>((c + 1) % 3)];
        int count = 0, same = 0;
        edge_faces(vf, a, b, count, same);
        if (count == 1) ++boundary;
        const char w = count > 2 ? kNonmanifold : (count == 2 && same == 2 ? kInconsistent : kKeep);
        if (w != kKeep && edge_key(a, b) < best) {
          best = edge_key(a, b);
          why[static_cast<std::size_t>(fi)] = w;
        }
      }
    }
    if (first_edge_pass) boundary_edges = boundary;
    first_edge_pass = false;
    std::fill(dirty_e.begin(), dirty_e.end(), 0);
    for (std::size_t i = 0; i < F.size(); ++i)
      if (why[i] != kKeep) {
        dead[i] = 1;
        ++(why[i] == kNonmanifold ? st.nonmanifold_edge_faces_removed : st.inconsistent_faces_removed);
      }
    if (std::find(dead.begin(), dead.end(), 1) != dead.end()) {
      remove_marked(vf);
      changed = true;
    }
    // Non-manifold vertices: the link (opposite edges of the incident faces) must be connected.
    if (!changed) {
      const auto nv = static_cast<std::ptrdiff_t>(vf.vertices());
      std::vector<char> fans(vf.vertices(), 0);
#pragma omp parallel
      {
        std::vector<int> local, parent;
#pragma omp for schedule(dynamic, 4096)
        for (std::ptrdiff_t vi = 0; vi < nv; ++vi) {
          const int v = static_cast<int>(vi);
          if (vf.begin(v) == vf.end(v) || (!first_vertex_pass && !dirty_v[static_cast<std::size_t>(vi)])) continue;
          local.clear();
          for (const int* f = vf.begin(v); f != vf.end(v); ++f)
            for (int c = 0; c < 3; ++c)
              if (F[static_cast<std::size_t>(*f)][static_cast<std::size_t>(c)] != v)
                local.push_back(F[static_cast<std::size_t>(*f)][static_cast<std::size_t>(c)]);
          std::sort(local.begin(), local.end());
          local.erase(std::unique(local.begin(), local.end()), local.end());
          parent.resize(local.size());
          std::iota(parent.begin(), parent.end(), 0);
          auto idx = [&](int x) { return static_cast<int>(std::lower_bound(local.begin(), local.end(), x) - local.begin()); };
          auto find = [&](int x) {
            while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
            return x;
          };
          int groups = static_cast<int>(local.size());
          for (const int* f = vf.begin(v); f != vf.end(v); ++f) {
            int o[2], k = 0;
            for (int c = 0; c < 3; ++c)
              if (F[static_cast<std::size_t>(*f)][static_cast<std::size_t>(c)] != v)
                o[k++] = F[static_cast<std::size_t>(*f)][static_cast<std::size_t>(c)];
            const int x = find(idx(o[0])), y = find(idx(o[1]));
            if (x != y) {
              parent[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
              --groups;
            }
          }
          fans[static_cast<std::size_t>(vi)] = groups > 1;
        }
      }
      first_vertex_pass = false;
      std::fill(dirty_v.begin(), dirty_v.end(), 0);
      for (std::ptrdiff_t vi = 0; vi < nv; ++vi)
        if (fans[static_cast<std::size_t>(vi)])
          for (const int* f = vf.begin(static_cast<int>(vi)); f != vf.end(static_cast<int>(vi)); ++f)
            if (!dead[static_cast<std::size_t>(*f)]) {
              dead[static_cast<std::size_t>(*f)] = 1;
              ++st.nonmanifold_vertex_faces_removed;
            }
      if (std::find(dead.begin(), dead.end(), 1) != dead.end()) {
        remove_marked(vf);
        changed = true;
      }
    }
    if (!changed) break;
    any = true;
  }
  return any;
}

void remove_small_components(std::vector<Face>& F, double fraction, RepairStats& st) {
  if (F.empty() || fraction <= 0) return;
  Faces M(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) M.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
  std::vector<int> comp;
  const int nc = face_components(M, comp);
  if (nc <= 1) return;
  std::vector<int> size(static_cast<std::size_t>(nc), 0);
  for (int c : comp) ++size[static_cast<std::size_t>(c)];
  const int largest = *std::max_element(size.begin(), size.end());
  std::vector<char> dead(F.size(), 0);
  for (int c = 0; c < nc; ++c)
    if (size[static_cast<std::size_t>(c)] < fraction * largest) {
      ++st.small_components_removed;
      st.small_component_faces_removed += size[static_cast<std::size_t>(c)];
    }
  for (std::size_t i = 0; i < F.size(); ++i)
    dead[i] = size[static_cast<std::size_t>(comp[i])] < fraction * largest;
  compact(F, dead);
}

/// Corner angle of the face of halfedge `g` (which points to v) at v.
double corner_angle(const SM& sm, SM::Halfedge_index g) {
  const auto& v = sm.point(sm.target(g));
  const auto& a = sm.point(sm.source(g));
  const auto& b = sm.point(sm.target(sm.next(g)));
  const Eigen::Vector3d e1(a.x() - v.x(), a.y() - v.y(), a.z() - v.z());
  const Eigen::Vector3d e2(b.x() - v.x(), b.y() - v.y(), b.z() - v.z());
  return std::atan2(e1.cross(e2).norm(), e1.dot(e2));
}

/// Angle of the hole at border vertex v: 2 pi minus the corner angles of the faces around v.
double hole_angle(const SM& sm, SM::Vertex_index v) {
  double sum = 0;
  for (auto g : CGAL::halfedges_around_target(sm.halfedge(v), sm))
    if (!sm.is_border(g)) sum += corner_angle(sm, g);
  return 2 * M_PI - sum;
}

/// Closes the hole bounded by border halfedge `h` by ear clipping, without new vertices: the ear
/// (a, b, c) at the loop vertex b with the smallest hole angle first; an ear whose chord (a, c)
/// is already an edge, or that Surface_mesh refuses, is skipped until a neighbour changes.
/// Appends the faces it adds to `added`; returns false when it got stuck with the hole still open.
bool clip_ears(SM& sm, SM::Halfedge_index h, std::vector<SM::Face_index>& added) {
  std::vector<SM::Vertex_index> ring;
  for (auto g = h;;) {
    ring.push_back(sm.source(g));
    g = sm.next(g);
    if (g == h) break;
  }
  const int n = static_cast<int>(ring.size());
  if (n < 3) return false;
  std::vector<int> prev(static_cast<std::size_t>(n)), next(static_cast<std::size_t>(n)),
      stamp(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    prev[static_cast<std::size_t>(i)] = (i + n - 1) % n;
    next[static_cast<std::size_t>(i)] = (i + 1) % n;
  }
  using Item = std::tuple<double, int, int>;  // hole angle, ring index, stamp
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (int i = 0; i < n; ++i) heap.emplace(hole_angle(sm, ring[static_cast<std::size_t>(i)]), i, 0);
  std::vector<char> gone(static_cast<std::size_t>(n), 0);
  int left = n;
  while (left > 3 && !heap.empty()) {
    const auto [angle, i, st] = heap.top();
    heap.pop();
    const auto ui = static_cast<std::size_t>(i);
    if (gone[ui] || st != stamp[ui]) continue;
    const int ip = prev[ui], in = next[ui];
    const auto a = ring[static_cast<std::size_t>(ip)], b = ring[ui], c = ring[static_cast<std::size_t>(in)];
    if (sm.halfedge(a, c) != SM::null_halfedge() || sm.halfedge(c, a) != SM::null_halfedge()) continue;
    const auto f = sm.add_face(a, b, c);
    if (f == SM::null_face()) continue;
    added.push_back(f);
    gone[ui] = 1;
    --left;
    next[static_cast<std::size_t>(ip)] = in;
    prev[static_cast<std::size_t>(in)] = ip;
    for (int j : {ip, in}) {
      const auto uj = static_cast<std::size_t>(j);
      heap.emplace(hole_angle(sm, ring[uj]), j, ++stamp[uj]);
    }
  }
  if (left != 3) return false;
  int i = 0;
  while (gone[static_cast<std::size_t>(i)]) ++i;
  const auto ui = static_cast<std::size_t>(i);
  const auto f = sm.add_face(ring[static_cast<std::size_t>(prev[ui])], ring[ui], ring[static_cast<std::size_t>(next[ui])]);
  if (f == SM::null_face()) return false;
  added.push_back(f);
  return true;
}

/// Step 4: fills every boundary loop; returns the number of loops that were found.
int fill_holes(const Points& V, std::vector<Face>& F, const RepairParams& params, RepairStats& st) {
  SM sm;
  std::unordered_map<int, SM::Vertex_index> vmap;
  std::vector<int> back;
  for (const auto& f : F)
    for (int v : f)
      if (vmap.emplace(v, SM::Vertex_index()).second) {
        vmap[v] = sm.add_vertex(point(V, v));
        back.push_back(v);
      }
  std::vector<Face> rejected;
  for (const auto& f : F) {
    const auto fd = sm.add_face(vmap[f[0]], vmap[f[1]], vmap[f[2]]);
    if (fd == SM::null_face()) rejected.push_back(f);
  }
  // Faces Surface_mesh refuses (would be non-manifold) count as removed; their holes get filled.
  st.nonmanifold_vertex_faces_removed += static_cast<int>(rejected.size());
  std::vector<SM::Halfedge_index> loops;
  std::vector<std::size_t> lengths;
  {
    std::vector<char> seen(sm.number_of_halfedges(), 0);
    std::size_t largest = 0, total = 0;
    for (auto h : sm.halfedges()) {
      if (!sm.is_border(h) || seen[h.idx()]) continue;
      loops.push_back(h);
      std::size_t len = 0;
      auto g = h;
      do {
        seen[g.idx()] = 1;
        ++len;
        g = sm.next(g);
      } while (g != h);
      lengths.push_back(len);
      largest = std::max(largest, len);
      total += len;
    }
    log_info("repair: ", loops.size(), " boundary loops, ", total, " boundary edges, largest loop ", largest);
  }
  int unfilled = 0;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const auto h = loops[l];
    if (!sm.is_border(h)) continue;  // closed meanwhile by an earlier fill
    std::vector<SM::Face_index> added;
    // Loop lengths are those of the walk above; a fill only closes loops, so a loop still open is
    // the one measured.
    const bool long_loop =
        params.max_cubic_loop_edges >= 0 && lengths[l] > static_cast<std::size_t>(params.max_cubic_loop_edges);
    if (long_loop) {
      if (params.long_loops_delaunay_first)
        PMP::triangulate_hole(sm, h, std::back_inserter(added), CGAL::parameters::do_not_use_cubic_algorithm(true));
      if (added.empty()) {
        ++st.holes_ear_clipped;
        if (!clip_ears(sm, h, added)) {
          st.hole_faces_added += static_cast<int>(added.size());  // partly filled, still open
          added.clear();
        }
      }
    } else {
      PMP::triangulate_hole(sm, h, std::back_inserter(added));
    }
    if (added.empty()) {
      ++unfilled;
    } else {
      ++st.holes_filled;
      st.hole_faces_added += static_cast<int>(added.size());
    }
  }
  st.holes_unfilled = unfilled;  // loops still open after this round
  if (unfilled > 0) log_info("repair: ", unfilled, " boundary loops left open this round");
  F.clear();
  for (auto fd : sm.faces()) {
    Face f;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(fd), sm))
      if (k < 3) f[static_cast<std::size_t>(k++)] = back[v.idx()];
    if (k == 3) F.push_back(f);
  }
  return static_cast<int>(loops.size());
}

/// Step 6: orientation of closed components by the sign of their volume; a negative component
/// inside another component's bounding box is taken to be a cavity and kept.
void orient_components(const Points& V, std::vector<Face>& F, RepairStats& st) {
  if (F.empty()) return;
  Faces M(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) M.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
  std::vector<int> comp;
  const int nc = face_components(M, comp);
  std::vector<double> vol(static_cast<std::size_t>(nc), 0.0);
  std::vector<Eigen::Vector3d> lo(static_cast<std::size_t>(nc), Eigen::Vector3d::Constant(1e300)),
      hi(static_cast<std::size_t>(nc), Eigen::Vector3d::Constant(-1e300));
  for (std::size_t i = 0; i < F.size(); ++i) {
    const Eigen::Vector3d a = V.row(F[i][0]), b = V.row(F[i][1]), c = V.row(F[i][2]);
    const auto ci = static_cast<std::size_t>(comp[i]);
    vol[ci] += a.dot(b.cross(c)) / 6.0;
    for (const auto* p : {&a, &b, &c}) {
      lo[ci] = lo[ci].cwiseMin(*p);
      hi[ci] = hi[ci].cwiseMax(*p);
    }
  }
  std::vector<char> flip(static_cast<std::size_t>(nc), 0);
  for (int c = 0; c < nc; ++c) {
    if (vol[static_cast<std::size_t>(c)] >= 0) continue;
    bool nested = false;
    for (int d = 0; d < nc && !nested; ++d)
      nested = d != c && (lo[static_cast<std::size_t>(d)].array() <= lo[static_cast<std::size_t>(c)].array()).all() &&
               (hi[static_cast<std::size_t>(d)].array() >= hi[static_cast<std::size_t>(c)].array()).all();
    if (!nested) {
      flip[static_cast<std::size_t>(c)] = 1;
      ++st.components_flipped;
    }
  }
  for (std::size_t i = 0; i < F.size(); ++i)
    if (flip[static_cast<std::size_t>(comp[i])]) std::swap(F[i][1], F[i][2]);
}

}  // namespace

RepairStats repair_mesh(TriangleMesh& mesh, const RepairParams& params) {
  params.validate();
  RepairStats st;
  std::vector<Face> F(static_cast<std::size_t>(mesh.F.rows()));
  for (std::size_t i = 0; i < F.size(); ++i)
    F[i] = {mesh.F(static_cast<Eigen::Index>(i), 0), mesh.F(static_cast<Eigen::Index>(i), 1),
            mesh.F(static_cast<Eigen::Index>(i), 2)};
  for (int round = 0; round < params.max_rounds; ++round) {
    st.rounds = round + 1;
    flip_degenerate_faces(mesh.V, F, st);
    int boundary = 0;
    const bool removed = remove_bad_faces(mesh.V, F, st, boundary);
    const std::size_t before = F.size();
    remove_small_components(F, params.min_component_fraction, st);
    int loops = 0;
    // Surface_mesh is only built when there is a boundary to fill (the common case has none).
    if (params.fill_holes && (boundary > 0 || F.size() != before)) loops = fill_holes(mesh.V, F, params, st);
    if (!removed && loops == 0) break;
    if (!params.fill_holes) break;
  }
  orient_components(mesh.V, F, st);
  mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) mesh.F.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
  return st;
}

}  // namespace rfeps::pipeline
