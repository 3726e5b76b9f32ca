#include "gt/features.h"

#include "core/errors.h"

#include <Eigen/Geometry>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <tuple>
#include <utility>

namespace rfeps::gt {

namespace {

constexpr double kPi = 3.14159265358979323846;

Points gather_rows(const Points& V, const std::vector<int>& idx) {
  Points P(static_cast<Eigen::Index>(idx.size()), 3);
  for (std::size_t i = 0; i < idx.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = V.row(idx[i]);
  return P;
}

std::string at_line(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return path;
  return path + ":" + std::to_string(m.line + 1);
}

// ABC files are dominated by their `surfaces:` section (per-face indices and per-vertex
// parameters), which is ignored. Parsing only the top-level `curves:` section is several times
// faster; the other sections' lines are blanked (not removed) so that line numbers in error
// messages stay right. Any line this simple scan does not understand (flow-style or multi-document
// files, directives) disables the shortcut and the whole text is parsed.
std::string keep_curves_section(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool keep = true;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    if (!line.empty() && line[0] != ' ' && line[0] != '\t' && line[0] != '#' && line[0] != '-' &&
        line[0] != '\r') {
      // A top-level key line: identifier, then ':' followed by a blank or the end of the line.
      std::size_t k = 0;
      while (k < line.size() && (std::isalnum(static_cast<unsigned char>(line[k])) || line[k] == '_')) ++k;
      const bool key_line = k > 0 && k < line.size() && line[k] == ':' &&
                            (k + 1 == line.size() || line[k + 1] == ' ' || line[k + 1] == '\r');
      if (!key_line) return text;
      keep = line.substr(0, k) == "curves";
    } else if (!line.empty() && line[0] == '-' && line.size() >= 3 && line.substr(0, 3) == "---") {
      return text;
    }
    if (keep) out.append(line);
    if (end < text.size()) out.push_back('\n');
    pos = end + 1;
  }
  return out;
}

}  // namespace

FeatureCurves chain_edges(const Points& V, const std::vector<std::array<int, 2>>& edges) {
  const int nv = static_cast<int>(V.rows());
  std::vector<std::array<int, 2>> E;
  E.reserve(edges.size());
  for (const auto& e : edges) {
    if (e[0] < 0 || e[0] >= nv || e[1] < 0 || e[1] >= nv)
      throw InvalidInputError("chain_edges: edge (" + std::to_string(e[0]) + ", " +
                              std::to_string(e[1]) + ") has a vertex index out of range [0, " +
                              std::to_string(nv) + ")");
    if (e[0] == e[1]) continue;
    E.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
  }
  std::sort(E.begin(), E.end());
  E.erase(std::unique(E.begin(), E.end()), E.end());

  // Adjacency (neighbour, edge id), sorted by neighbour so that walks are deterministic.
  std::vector<std::vector<std::pair<int, int>>> adj(static_cast<std::size_t>(nv));
  for (std::size_t i = 0; i < E.size(); ++i) {
    adj[static_cast<std::size_t>(E[i][0])].push_back({E[i][1], static_cast<int>(i)});
    adj[static_cast<std::size_t>(E[i][1])].push_back({E[i][0], static_cast<int>(i)});
  }
  for (auto& a : adj) std::sort(a.begin(), a.end());
  std::vector<char> used(E.size(), 0);
  auto degree = [&](int v) { return adj[static_cast<std::size_t>(v)].size(); };
  auto next_unused = [&](int v) -> std::pair<int, int> {
    for (const auto& [w, e] : adj[static_cast<std::size_t>(v)])
      if (!used[static_cast<std::size_t>(e)]) return {w, e};
    return {-1, -1};
  };

  FeatureCurves out;
  auto walk = [&](int start, bool closed) {
    std::vector<int> path{start};
    int cur = start;
    for (;;) {
      auto [w, e] = next_unused(cur);
      if (e < 0) break;
      used[static_cast<std::size_t>(e)] = 1;
      path.push_back(w);
      cur = w;
      if (closed ? w == start : degree(w) != 2) break;
    }
    out.curves.push_back(gather_rows(V, path));
  };
  // Open chains between vertices of degree != 2, then the closed loops that are left.
  for (int v = 0; v < nv; ++v)
    if (degree(v) != 2)
      while (next_unused(v).second >= 0) walk(v, false);
  for (int v = 0; v < nv; ++v)
    while (next_unused(v).second >= 0) walk(v, true);
  return out;
}

std::vector<std::array<int, 2>> sharp_edges(const TriangleMesh& mesh, double threshold_deg) {
  if (!(threshold_deg >= 0 && threshold_deg < 180))
    throw InvalidInputError("dihedral_features: threshold_deg must be in [0, 180), got " +
                            std::to_string(threshold_deg));
  mesh.validate("dihedral_features");
  const Eigen::Index nf = mesh.F.rows();
  std::vector<Eigen::Vector3d> fn(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d A = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d B = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d C = mesh.V.row(mesh.F(f, 2)).transpose();
    const Eigen::Vector3d c = (B - A).cross(C - A);
    const double n = c.norm();
    fn[static_cast<std::size_t>(f)] = n > 0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
  }
  // Half-edges (lo, hi, face, forward?) grouped by their undirected edge.
  std::vector<std::tuple<int, int, int, bool>> he;
  he.reserve(static_cast<std::size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (a == b) continue;
      he.emplace_back(std::min(a, b), std::max(a, b), static_cast<int>(f), a < b);
    }
  std::sort(he.begin(), he.end());
  std::vector<std::array<int, 2>> sharp;
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && std::get<0>(he[j]) == std::get<0>(he[i]) &&
           std::get<1>(he[j]) == std::get<1>(he[i]))
      ++j;
    if (j - i == 2) {
      const auto& [a, b, f1, fw1] = he[i];
      const auto& [a2, b2, f2, fw2] = he[i + 1];
      (void)a2;
      (void)b2;
      const Eigen::Vector3d n1 = fn[static_cast<std::size_t>(f1)];
      Eigen::Vector3d n2 = fn[static_cast<std::size_t>(f2)];
      if (fw1 == fw2) n2 = -n2;  // inconsistent orientation: compare as if consistent
      if (n1.squaredNorm() > 0 && n2.squaredNorm() > 0) {
        const double angle = std::atan2(n1.cross(n2).norm(), n1.dot(n2)) * 180.0 / kPi;
        if (angle > threshold_deg) sharp.push_back({a, b});
      }
    }
    i = j;
  }
  return sharp;
}

FeatureCurves dihedral_features(const TriangleMesh& mesh, double threshold_deg) {
  return chain_edges(mesh.V, sharp_edges(mesh, threshold_deg));
}

std::vector<std::string> abc_feature_candidates(const std::string& mesh_path) {
  namespace fs = std::filesystem;
  const fs::path p(mesh_path);
  const fs::path dir = p.parent_path();
  const std::string stem = p.stem().string();
  std::vector<std::string> out{(dir / (stem + ".yml")).string(), (dir / (stem + ".yaml")).string()};
  // ABC chunks name the mesh <id>_trimesh_<k>.obj and its features <id>_features_<k>.yml.
  const std::string tag = "_trimesh_";
  const auto pos = stem.rfind(tag);
  if (pos != std::string::npos) {
    const std::string feat = stem.substr(0, pos) + "_features_" + stem.substr(pos + tag.size());
    out.push_back((dir / (feat + ".yml")).string());
  }
  return out;
}

FeatureCurves read_abc_features(const std::string& yml_path, const TriangleMesh& mesh) {
  std::string text;
  {
    std::ifstream in(yml_path, std::ios::binary);
    if (!in) throw IoError(yml_path + ": cannot open the ABC feature file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw IoError(yml_path + ": cannot read the ABC feature file");
    text = ss.str();
  }
  YAML::Node root;
  try {
    root = YAML::Load(keep_curves_section(text));
  } catch (const YAML::Exception& e) {
    const std::string where =
        e.mark.line >= 0 ? yml_path + ":" + std::to_string(e.mark.line + 1) : yml_path;
    throw InvalidInputError(where + ": invalid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) throw InvalidInputError(yml_path + ": no 'curves' key");
  if (!root.IsMap())
    throw InvalidInputError(yml_path + ": expected a mapping with a 'curves' key at the top level");
  const YAML::Node curves = root["curves"];
  if (!curves) throw InvalidInputError(yml_path + ": no 'curves' key");
  FeatureCurves out;
  if (curves.IsNull()) return out;
  if (!curves.IsSequence())
    throw InvalidInputError(at_line(yml_path, curves) + ": 'curves' must be a sequence");
  const long nv = static_cast<long>(mesh.V.rows());
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const YAML::Node cv = curves[c];
    const std::string what = "curves[" + std::to_string(c) + "]";
    if (!cv.IsMap()) throw InvalidInputError(at_line(yml_path, cv) + ": " + what + " is not a mapping");
    const YAML::Node sharp = cv["sharp"];
    if (!sharp) throw InvalidInputError(at_line(yml_path, cv) + ": " + what + " has no 'sharp' key");
    bool is_sharp = false;
    if (!sharp.IsScalar() || !YAML::convert<bool>::decode(sharp, is_sharp))
      throw InvalidInputError(at_line(yml_path, sharp) + ": " + what +
                              ".sharp must be true or false");
    const YAML::Node vi = cv["vert_indices"];
    if (!vi) throw InvalidInputError(at_line(yml_path, cv) + ": " + what + " has no 'vert_indices' key");
    if (!vi.IsSequence())
      throw InvalidInputError(at_line(yml_path, vi) + ": " + what + ".vert_indices must be a sequence");
    std::vector<int> idx;
    idx.reserve(vi.size());
    for (std::size_t k = 0; k < vi.size(); ++k) {
      const YAML::Node x = vi[k];
      long v = 0;
      if (!x.IsScalar() || !YAML::convert<long>::decode(x, v))
        throw InvalidInputError(at_line(yml_path, x) + ": " + what + ".vert_indices[" +
                                std::to_string(k) + "] is not an integer");
      if (v < 0 || v >= nv)
        throw InvalidInputError(at_line(yml_path, x) + ": " + what + ".vert_indices[" +
                                std::to_string(k) + "] = " + std::to_string(v) +
                                " is out of range (the mesh has " + std::to_string(nv) +
                                " vertices)");
      idx.push_back(static_cast<int>(v));
    }
    if (is_sharp && idx.size() >= 2) out.curves.push_back(gather_rows(mesh.V, idx));
  }
  return out;
}

}  // namespace rfeps::gt
