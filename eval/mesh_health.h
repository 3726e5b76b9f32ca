#pragma once
/// \file mesh_health.h
/// Combinatorial and geometric health figures of a triangle mesh (typically a reconstruction):
/// counts, boundary and non-manifold elements, components, Euler characteristic and genus,
/// orientation consistency, degenerate faces and (optionally, through CGAL) self-intersections.
/// CGAL is confined to mesh_health.cpp.

#include "core/types.h"

#include <cstddef>
#include <optional>

namespace rfeps::eval {

struct MeshHealthParams {
  /// Run CGAL's self-intersection test (Polygon_mesh_processing::self_intersections). It is
  /// O(#F log #F) with a large constant, hence optional; it runs only on edge- and vertex-manifold
  /// meshes (a CGAL Surface_mesh cannot hold the others).
  bool self_intersections = false;
  /// A face is degenerate when its area is at most this fraction of (longest edge)^2 / 2, or when
  /// it repeats a vertex index. Dimensionless.
  double degenerate_relative_area = 1e-12;

  /// Throws InvalidInputError when degenerate_relative_area is negative or not finite.
  void validate() const;
};

struct MeshHealth {
  std::size_t n_vertices = 0;             ///< rows of V
  std::size_t n_faces = 0;                ///< rows of F
  std::size_t n_isolated_vertices = 0;    ///< vertices used by no face (excluded from chi)
  std::size_t n_edges = 0;                ///< distinct undirected edges
  std::size_t n_boundary_edges = 0;       ///< edges with one incident face
  std::size_t n_nonmanifold_edges = 0;    ///< edges with three or more incident faces
  /// Vertices whose incident faces form more than one fan when faces are joined across
  /// manifold (two-face) edges only: bow-ties and the vertices of non-manifold edges.
  std::size_t n_nonmanifold_vertices = 0;
  std::size_t n_components = 0;           ///< connected components (faces sharing vertices)
  long euler_characteristic = 0;          ///< chi = V_used - E + F (index-degenerate faces excluded)
  bool closed = false;                    ///< no boundary edges
  bool manifold = false;                  ///< no non-manifold edges or vertices
  /// Two faces on a manifold edge traverse it in opposite directions, for every such edge.
  bool consistently_oriented = false;
  std::size_t n_inconsistent_edges = 0;   ///< manifold edges traversed twice in the same direction
  /// Total genus sum_c g_c = (2 #components - chi) / 2, when closed, manifold and consistently
  /// oriented; empty otherwise.
  std::optional<long> genus;
  std::size_t n_degenerate_faces = 0;     ///< zero-area faces (see MeshHealthParams)
  bool self_intersections_checked = false;  ///< whether CGAL's test ran
  /// Pairs of distinct faces that intersect other than in a shared vertex or edge (only when
  /// checked).
  std::optional<std::size_t> n_self_intersecting_pairs;
};

/// Health figures of `mesh`. Throws InvalidInputError on NaN/Inf vertices or face indices out of
/// range (an empty mesh is valid and yields zeros).
MeshHealth mesh_health(const TriangleMesh& mesh, const MeshHealthParams& params = {});

}  // namespace rfeps::eval
