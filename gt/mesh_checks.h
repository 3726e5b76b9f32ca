#pragma once
/// \file mesh_checks.h
/// Topological and geometric sanity checks of a triangle mesh: closedness, edge and vertex
/// manifoldness, consistent orientation, degenerate faces, connected components, Euler
/// characteristic, signed volume. Used to validate ground-truth models and reconstructions. The
/// connectivity figures come from core/mesh_topology.h (shared with pipeline::check_mesh and
/// eval::mesh_health); the degenerate-face tolerance, area and volume are this checker's own.

#include "core/types.h"

#include <cstddef>

namespace rfeps::gt {

struct MeshReport {
  std::size_t vertices = 0;            ///< #V referenced by at least one face
  std::size_t unreferenced_vertices = 0;  ///< rows of V used by no face
  std::size_t edges = 0;               ///< distinct undirected edges
  std::size_t faces = 0;               ///< #F
  std::size_t boundary_edges = 0;      ///< edges with one face
  std::size_t nonmanifold_edges = 0;   ///< edges with more than two faces
  std::size_t inconsistent_edges = 0;  ///< two-face edges traversed in the same direction by both
  std::size_t nonmanifold_vertices = 0;  ///< vertices whose faces do not form one fan across manifold edges
  std::size_t degenerate_faces = 0;    ///< faces with repeated indices or area <= area_eps
  std::size_t components = 0;          ///< connected components (through shared edges)
  long euler = 0;                      ///< V - E + F (referenced vertices; faces repeating an index excluded)
  double area = 0;                     ///< total surface area
  double signed_volume = 0;            ///< sum of signed tetrahedron volumes (> 0: outward)

  /// Closed, edge- and vertex-manifold, consistently oriented, no degenerate face.
  bool closed_manifold() const {
    return boundary_edges == 0 && nonmanifold_edges == 0 && inconsistent_edges == 0 &&
           nonmanifold_vertices == 0 && degenerate_faces == 0 && faces > 0;
  }
  /// Genus of a closed orientable surface with `components` components: (2C - chi) / 2.
  long genus() const { return (2 * static_cast<long>(components) - euler) / 2; }
};

/// Analyzes `mesh` (V #V by 3, F #F by 3). A face is degenerate when two of its indices are
/// equal or its area is <= `area_eps` times the squared bounding-box diagonal.
/// Throws InvalidInputError on face indices out of range or NaN/Inf vertices.
MeshReport check_mesh(const TriangleMesh& mesh, double area_eps = 1e-14);

}  // namespace rfeps::gt
