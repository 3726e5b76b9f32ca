#include "baselines/advancing_front.h"

#include "core/errors.h"
#include "core/stopwatch.h"

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

namespace rfeps::baselines {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Facet = std::array<std::size_t, 3>;

// Orients faces consistently over each patch of faces connected through edges shared by exactly
// two faces, then flips a patch when its area-weighted agreement with the point normals is
// negative. Returns the number of patches.
std::size_t orient_faces(Faces& F, const Points& V, const Points& N, std::size_t& flipped) {
  const Eigen::Index nf = F.rows();
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  Faces G = F;  // the re-oriented faces
  auto has_directed = [&](int f, int a, int b) {
    for (int c = 0; c < 3; ++c)
      if (G(f, c) == a && G(f, (c + 1) % 3) == b) return true;
    return false;
  };
  std::vector<int> patch(static_cast<std::size_t>(nf), -1);
  std::vector<char> flip(static_cast<std::size_t>(nf), 0);  // relative to CGAL's output
  std::size_t patches = 0;
  std::vector<int> stack;
  for (Eigen::Index s = 0; s < nf; ++s) {
    if (patch[static_cast<std::size_t>(s)] >= 0) continue;
    const int pid = static_cast<int>(patches++);
    patch[static_cast<std::size_t>(s)] = pid;
    stack.assign(1, static_cast<int>(s));
    std::vector<int> members;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      members.push_back(f);
      for (int c = 0; c < 3; ++c) {
        const int a = G(f, c), b = G(f, (c + 1) % 3);
        const auto& adj = edge_faces[{std::min(a, b), std::max(a, b)}];
        if (adj.size() != 2) continue;
        const int g = adj[0] == f ? adj[1] : adj[0];
        if (patch[static_cast<std::size_t>(g)] >= 0) continue;
        // Consistent neighbours traverse the shared edge in opposite directions.
        if (has_directed(g, a, b)) {
          std::swap(G(g, 1), G(g, 2));
          flip[static_cast<std::size_t>(g)] = 1;
        }
        patch[static_cast<std::size_t>(g)] = pid;
        stack.push_back(g);
      }
    }
    // Area-weighted vote of the patch against the vertex normals.
    double vote = 0;
    for (int f : members) {
      const Eigen::Vector3d A = V.row(G(f, 0)).transpose(), B = V.row(G(f, 1)).transpose(),
                            C = V.row(G(f, 2)).transpose();
      const Eigen::Vector3d n2a = (B - A).cross(C - A);
      const Eigen::Vector3d nv =
          (N.row(G(f, 0)) + N.row(G(f, 1)) + N.row(G(f, 2))).transpose();
      vote += n2a.dot(nv);
    }
    if (vote < 0)
      for (int f : members) {
        std::swap(G(f, 1), G(f, 2));
        flip[static_cast<std::size_t>(f)] ^= 1;
      }
  }
  flipped = static_cast<std::size_t>(std::count(flip.begin(), flip.end(), 1));
  F = G;
  return patches;
}
}  // namespace

void AdvancingFrontParams::validate() const {
  if (!(radius_ratio_bound > 0) || !std::isfinite(radius_ratio_bound))
    throw InvalidInputError("gd.radius_ratio_bound: must be finite and > 0, got " +
                            std::to_string(radius_ratio_bound));
  if (!(beta > 0 && beta < M_PI))
    throw InvalidInputError("gd.beta: must be in (0, pi) radians, got " + std::to_string(beta));
}

AdvancingFrontResult advancing_front_reconstruct(const PointCloud& in,
                                                 const AdvancingFrontParams& params) {
  params.validate();
  in.validate("gd input");
  if (params.orient && !in.has_normals())
    throw InvalidInputError("gd input: needs an oriented point cloud (normals orient the output)");
  if (in.size() < 4)
    throw InvalidInputError("gd input: needs at least 4 points, got " + std::to_string(in.size()));

  AdvancingFrontResult out;
  Stopwatch sw;
  std::vector<Point> pts(static_cast<std::size_t>(in.size()));
  for (Eigen::Index i = 0; i < in.size(); ++i)
    pts[static_cast<std::size_t>(i)] = Point(in.P(i, 0), in.P(i, 1), in.P(i, 2));
  std::vector<Facet> facets;
  CGAL::advancing_front_surface_reconstruction(pts.begin(), pts.end(), std::back_inserter(facets),
                                               params.radius_ratio_bound, params.beta);

  out.mesh.V = in.P;
  out.mesh.F.resize(static_cast<Eigen::Index>(facets.size()), 3);
  for (std::size_t f = 0; f < facets.size(); ++f)
    for (int c = 0; c < 3; ++c)
      out.mesh.F(static_cast<Eigen::Index>(f), c) = static_cast<int>(facets[f][static_cast<std::size_t>(c)]);
  if (params.orient) out.patches = orient_faces(out.mesh.F, out.mesh.V, in.N, out.flipped_faces);
  out.seconds = sw.seconds();
  return out;
}

}  // namespace rfeps::baselines
