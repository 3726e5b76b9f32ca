#include "pipeline/feature_lines.h"

#include "core/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <utility>

namespace rfeps::pipeline {

void FeatureLineParams::validate() const {
  if (!(dihedral_min_deg >= 0.0 && dihedral_min_deg <= 180.0))
    throw InvalidInputError("feature line parameters: dihedral_min_deg must be in [0, 180], got " +
                            std::to_string(dihedral_min_deg));
  if (!(dihedral_max_deg >= dihedral_min_deg && dihedral_max_deg <= 180.0))
    throw InvalidInputError("feature line parameters: dihedral_max_deg must be in [dihedral_min_deg, 180], got " +
                            std::to_string(dihedral_max_deg));
}

FeatureCurves extract_feature_lines(const TriangleMesh& mesh, const std::vector<char>& is_edge_point,
                                    const FeatureLineParams& params) {
  params.validate();
  if (static_cast<Eigen::Index>(is_edge_point.size()) != mesh.V.rows())
    throw InvalidInputError("feature lines: " + std::to_string(is_edge_point.size()) +
                            " edge flags for " + std::to_string(mesh.V.rows()) + " vertices");
  const double pi = std::acos(-1.0);
  const Faces& F = mesh.F;
  std::vector<Eigen::Vector3d> fn(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(F(f, 0)), b = mesh.V.row(F(f, 1)), c = mesh.V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    fn[static_cast<std::size_t>(f)] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
  }
  // Edge -> incident faces, for edges between two edge points.
  std::unordered_map<std::uint64_t, std::vector<int>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = F(f, k), b = F(f, (k + 1) % 3);
      if (!is_edge_point[static_cast<std::size_t>(a)] || !is_edge_point[static_cast<std::size_t>(b)]) continue;
      if (a > b) std::swap(a, b);
      edges[(static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b)]
          .push_back(static_cast<int>(f));
    }
  std::vector<std::pair<int, int>> kept;
  for (const auto& [key, faces] : edges) {
    if (faces.size() != 2) continue;
    const double c = std::clamp(fn[static_cast<std::size_t>(faces[0])].dot(fn[static_cast<std::size_t>(faces[1])]), -1.0, 1.0);
    const double dihedral = 180.0 - std::acos(c) * 180.0 / pi;  // 180 = flat
    if (dihedral < params.dihedral_min_deg || dihedral > params.dihedral_max_deg) continue;
    kept.emplace_back(static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu));
  }
  std::sort(kept.begin(), kept.end());  // deterministic output order
  // Adjacency of the feature graph.
  std::unordered_map<int, std::vector<int>> adj;
  for (const auto& [a, b] : kept) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  for (auto& [v, list] : adj) std::sort(list.begin(), list.end());
  std::unordered_map<std::uint64_t, char> used;
  auto key = [](int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  };
  FeatureCurves out;
  auto trace = [&](int start, int next) {
    std::vector<int> chain = {start};
    int prev = start, cur = next;
    used[key(prev, cur)] = 1;
    for (;;) {
      chain.push_back(cur);
      const auto& nb = adj[cur];
      if (nb.size() != 2 || cur == start) break;
      const int nx = nb[0] == prev ? nb[1] : nb[0];
      if (used.count(key(cur, nx))) break;
      used[key(cur, nx)] = 1;
      prev = cur;
      cur = nx;
    }
    Points C(static_cast<Eigen::Index>(chain.size()), 3);
    for (std::size_t i = 0; i < chain.size(); ++i) C.row(static_cast<Eigen::Index>(i)) = mesh.V.row(chain[i]);
    out.curves.push_back(std::move(C));
  };
  std::vector<int> verts;
  for (const auto& [v, list] : adj) verts.push_back(v);
  std::sort(verts.begin(), verts.end());
  for (int v : verts)  // open chains start at corners and ends
    if (adj[v].size() != 2)
      for (int w : adj[v])
        if (!used.count(key(v, w))) trace(v, w);
  for (int v : verts)  // what is left are closed loops
    for (int w : adj[v])
      if (!used.count(key(v, w))) trace(v, w);
  return out;
}

}  // namespace rfeps::pipeline
