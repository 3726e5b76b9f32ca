#pragma once
/// \file mesh_check.h
/// Combinatorial checks of the output guarantees of step 7 (closed, 2-manifold, consistently
/// oriented, outward, no degenerate faces), plus small mesh utilities shared by the pipeline.
/// The connectivity figures come from core/mesh_topology.h (shared with gt::check_mesh and
/// eval::mesh_health); the exact collinearity test and the volume are this checker's own.

#include "core/types.h"

#include <array>
#include <vector>

namespace rfeps::pipeline {

/// What check_mesh found. Edges are undirected vertex pairs of face sides.
struct MeshCheck {
  int faces = 0;                 ///< number of faces
  int vertices = 0;              ///< number of referenced vertices
  int edges = 0;                 ///< number of distinct undirected edges
  int boundary_edges = 0;        ///< edges with exactly one incident face
  int nonmanifold_edges = 0;     ///< edges with more than two incident faces
  int inconsistent_edges = 0;    ///< two-face edges traversed in the same direction by both faces
  int nonmanifold_vertices = 0;  ///< vertices whose faces form more than one fan across manifold edges
  int degenerate_faces = 0;      ///< repeated vertex index, or three exactly collinear vertices
  int duplicate_faces = 0;       ///< faces with the same vertex set as an earlier face
  int unreferenced_vertices = 0; ///< rows of V used by no face
  int components = 0;            ///< edge-connected components of faces
  int genus = -1;                ///< sum of component genera (2C - V + E - F)/2 when closed manifold, else -1
  double volume = 0.0;           ///< signed enclosed volume (divergence theorem); > 0 when outward

  bool closed() const { return faces > 0 && boundary_edges == 0 && nonmanifold_edges == 0; }
  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
  bool oriented() const { return inconsistent_edges == 0; }
  /// All output guarantees: closed, 2-manifold, consistently and outward oriented, no degenerate
  /// or duplicate faces.
  bool valid() const {
    return closed() && manifold() && oriented() && degenerate_faces == 0 && duplicate_faces == 0 &&
           volume > 0;
  }
};

/// Runs every check on `mesh`. Throws InvalidInputError on a face index out of range.
/// Degeneracy uses CGAL's exact collinearity predicate.
MeshCheck check_mesh(const TriangleMesh& mesh);

/// Vertex -> incident faces (compressed rows): the faces of vertex v are
/// face[start[v]] .. face[start[v+1] - 1], ascending, each once even where it repeats v; vertices
/// 0 .. max index. Throws InvalidInputError on a negative index.
struct VertexFaces {
  explicit VertexFaces(const Faces& F);
  explicit VertexFaces(const std::vector<std::array<int, 3>>& F);
  std::size_t vertices() const { return start.empty() ? 0 : start.size() - 1; }
  const int* begin(int v) const { return face.data() + start[static_cast<std::size_t>(v)]; }
  const int* end(int v) const { return face.data() + start[static_cast<std::size_t>(v) + 1]; }
  std::vector<std::size_t> start;
  std::vector<int> face;
};

/// Face-to-component id (edge-connected: faces sharing an undirected edge, a face with a repeated
/// vertex also along its edge (a, a)), ids 0..C-1 in order of the first face; returns C. Linear
/// in the faces (through VertexFaces). Throws InvalidInputError on a negative index.
int face_components(const Faces& F, std::vector<int>& component);

/// Removes rows of V referenced by no face and renumbers F. `old_index` (optional) receives, for
/// each kept vertex, its row in the input.
void remove_unreferenced_vertices(TriangleMesh& mesh, std::vector<int>* old_index = nullptr);

/// Signed volume enclosed by the faces (positive when a closed mesh is outward oriented).
double signed_volume(const Points& V, const Faces& F);

}  // namespace rfeps::pipeline
