#pragma once
/// \file mesh_topology.h
/// The one combinatorial analysis of a triangle mesh's connectivity that every mesh check of the
/// project builds on (gt::check_mesh for ground-truth models, pipeline::check_mesh for the output
/// guarantees of step 7, eval::mesh_health for the reports). Geometry-dependent figures (what counts
/// as a degenerate face, areas, volumes) stay with those callers, each with its own documented
/// tolerance; everything that depends only on the face indices is computed here, once.

#include "core/types.h"

#include <cstddef>
#include <optional>
#include <vector>

namespace rfeps {

/// Connectivity figures of a face list. Faces that repeat a vertex index ("index-degenerate")
/// have no well-defined edges: they are counted in `index_degenerate_faces` and left out of every
/// other figure.
struct MeshTopology {
  std::size_t faces = 0;                   ///< rows of F
  std::size_t index_degenerate_faces = 0;  ///< faces repeating a vertex index
  std::size_t valid_faces = 0;             ///< faces - index_degenerate_faces
  std::size_t referenced_vertices = 0;     ///< vertices used by a valid face
  std::size_t unreferenced_vertices = 0;   ///< the other rows of V
  std::size_t edges = 0;                   ///< distinct undirected edges of valid faces
  std::size_t boundary_edges = 0;          ///< edges with one incident face
  std::size_t nonmanifold_edges = 0;       ///< edges with three or more incident faces
  std::size_t inconsistent_edges = 0;      ///< two-face edges traversed in the same direction by both
  /// Vertices whose incident faces form more than one fan when faces are joined across manifold
  /// (two-face) edges only: bow-ties, and the vertices of non-manifold edges.
  std::size_t nonmanifold_vertices = 0;
  std::size_t duplicate_faces = 0;         ///< valid faces with the vertex set of an earlier face
  std::size_t edge_components = 0;         ///< components of faces joined through shared edges
  std::size_t vertex_components = 0;       ///< components of faces joined through shared vertices
  long euler = 0;                          ///< chi = referenced_vertices - edges + valid_faces

  bool closed() const { return valid_faces > 0 && boundary_edges == 0; }
  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
  bool consistently_oriented() const { return inconsistent_edges == 0; }
  /// Total genus sum_c g_c = (2 C - chi) / 2 over the C edge components, defined for a closed,
  /// manifold, consistently oriented mesh (empty otherwise, or if 2C - chi is odd or negative).
  std::optional<long> genus() const;
};

/// Analyzes the faces `F` (#F by 3) over `n_vertices` vertices. `face_component` (optional)
/// receives, per face, its edge-component id (0..C-1 in order of first appearance; -1 for an
/// index-degenerate face). Throws InvalidInputError on an index outside [0, n_vertices).
MeshTopology analyze_topology(const Faces& F, Eigen::Index n_vertices,
                              std::vector<int>* face_component = nullptr);

/// Disjoint-set forest with path halving; unite() keeps the smaller index as the root, so the
/// roots do not depend on the order of the calls.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n);
  std::size_t find(std::size_t x);
  /// Returns true when a and b were in different sets.
  bool unite(std::size_t a, std::size_t b);

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace rfeps
