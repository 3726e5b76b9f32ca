// Step 6, CGAL backend: unscreened Poisson with Delaunay-refinement surface meshing
// (CGAL::poisson_surface_reconstruction_delaunay), as in the authors' code. CGAL's Poisson headers
// stay in this file.
#include "pipeline/base_surface.h"

#include "core/errors.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>

#include <utility>
#include <vector>

namespace rfeps::pipeline::detail {

TriangleMesh cgal_poisson(const PointCloud& cloud, const BaseSurfaceParams& params, double delta) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Pwn = std::pair<K::Point_3, K::Vector_3>;
  std::vector<Pwn> pts(static_cast<std::size_t>(cloud.size()));
  for (Eigen::Index i = 0; i < cloud.size(); ++i)
    pts[static_cast<std::size_t>(i)] = {K::Point_3(cloud.P(i, 0), cloud.P(i, 1), cloud.P(i, 2)),
                                        K::Vector_3(cloud.N(i, 0), cloud.N(i, 1), cloud.N(i, 2))};
  CGAL::Surface_mesh<K::Point_3> sm;
  const bool ok = CGAL::poisson_surface_reconstruction_delaunay(
      pts.begin(), pts.end(), CGAL::First_of_pair_property_map<Pwn>(),
      CGAL::Second_of_pair_property_map<Pwn>(), sm, delta, params.cgal_angle_deg,
      params.cgal_radius, params.cgal_distance);
  if (!ok || sm.number_of_faces() == 0)
    throw InvalidInputError("base surface: CGAL Poisson reconstruction failed (no surface)");
  TriangleMesh out;
  out.V.resize(static_cast<Eigen::Index>(sm.number_of_vertices()), 3);
  std::vector<int> id(sm.num_vertices(), -1);
  Eigen::Index k = 0;
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.V.row(k) << p.x(), p.y(), p.z();
    id[static_cast<std::size_t>(v.idx())] = static_cast<int>(k++);
  }
  out.F.resize(static_cast<Eigen::Index>(sm.number_of_faces()), 3);
  Eigen::Index f = 0;
  for (auto fd : sm.faces()) {
    int c = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(fd), sm)) {
      if (c < 3) out.F(f, c) = id[static_cast<std::size_t>(v.idx())];
      ++c;
    }
    if (c == 3) ++f;
  }
  out.F.conservativeResize(f, 3);
  return out;
}

}  // namespace rfeps::pipeline::detail
