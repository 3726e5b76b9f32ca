#pragma once
/// \file mesh_repair.h
/// Repair of the restricted dual (step 7) into a closed, 2-manifold, consistently oriented mesh.
///
/// Where the dual of the restricted power diagram is not a closed 2-manifold (a dual edge crossing
/// the base surface several times, power cells that are not disks, thin parts, slivers), the
/// offending faces are removed and the resulting holes filled:
///  0. a face with exactly collinear vertices (a zero-area sliver; e.g. three edge points on one
///     straight feature line, after unprojection) is flipped away: it and the face across its
///     longest edge (a,c,d) become (a,b,d), (b,c,d) — closed, manifold, no vertex moved;
///  1. remove the remaining degenerate faces (repeated vertex, exactly collinear vertices) and duplicated faces;
///  2. remove every face around an edge with more than two faces, or with two faces traversing it
///     in the same direction; remove every face around a non-manifold vertex; repeat until none;
///  3. remove components with fewer faces than a fraction of the largest one;
///  4. fill every boundary loop with CGAL::Polygon_mesh_processing::triangulate_hole (Liepa's
///     minimal-area/dihedral triangulation on the boundary vertices only: no new vertices, so
///     every vertex stays an input point; existing edges are never duplicated). CGAL searches the
///     3D Delaunay triangulation of the loop's vertices first and falls back to the search over all
///     triangulations, cubic in the loop length. Loops longer than `max_cubic_loop_edges` (the
///     2000-edge loops of some baselines' duals took CGAL up to 50 minutes a case) are closed by
///     ear clipping instead: the vertex with the smallest hole angle (2 pi minus the corner angles
///     of its faces) first, skipping ears whose chord is already an edge;
///  5. repeat 1-4 until valid or `max_rounds` is reached;
///  6. flip components whose enclosed volume is negative unless they nest inside another component.
/// Every removal and addition is counted in RepairStats.

#include "core/types.h"

namespace rfeps::pipeline {

/// Parameters of the repair.
struct RepairParams {
  /// Maximum number of remove/fill rounds.
  int max_rounds = 8;
  /// Components with fewer faces than this fraction of the largest component are removed.
  double min_component_fraction = 0.01;
  /// Fill the holes left by the removals (off: the result keeps its boundaries, and says so).
  bool fill_holes = true;
  /// Boundary loops with more edges than this are closed by ear clipping, not by CGAL (a loop the
  /// clipping cannot finish stays partly open and is counted in `holes_unfilled`). -1: no limit,
  /// CGAL fills every loop (the behaviour of executor versions without "dual-repair-2").
  /// Measured on EAR+RVD of the wedge120 (50K points, EAR's 200K; 1111 loops, the largest 2432
  /// edges): clean 785 s -> 8 s, F1 0.720 -> 0.737, NC 0.896 -> 0.923, CD equal; 0.25% noise
  /// 2921 s -> 8 s, F1 0.711 -> 0.743.
  int max_cubic_loop_edges = 300;
  /// Long loops first try CGAL's triangulation in the 3D Delaunay search space of their vertices
  /// (without the cubic fallback), then the ear clipping. Off by default: on the two cases above
  /// it gave F1 0.703 / 0.708 and NC 0.918 / 0.908, its faces running along thin holes.
  bool long_loops_delaunay_first = false;
  /// Throws InvalidInputError naming the offending field.
  void validate() const;
};

/// What the repair did.
struct RepairStats {
  int degenerate_faces_flipped = 0;        ///< collinear faces removed by the flip of step 0
  int degenerate_faces_removed = 0;        ///< repeated-index or collinear faces
  int duplicate_faces_removed = 0;         ///< faces with the vertex set of another face
  int nonmanifold_edge_faces_removed = 0;  ///< faces around edges with > 2 faces
  int inconsistent_faces_removed = 0;      ///< faces around edges traversed twice in one direction
  int nonmanifold_vertex_faces_removed = 0;///< faces around vertices with several fans
  int small_components_removed = 0;        ///< components below min_component_fraction
  int small_component_faces_removed = 0;   ///< their faces
  int holes_filled = 0;                    ///< boundary loops triangulated
  int hole_faces_added = 0;                ///< faces created by hole filling
  int holes_unfilled = 0;                  ///< boundary loops the hole filler could not close
  int holes_ear_clipped = 0;               ///< long loops handed to the ear-clipping fallback
  int components_flipped = 0;              ///< components whose orientation was reversed
  int rounds = 0;                          ///< remove/fill rounds run
  /// Number of faces removed or added in total (0 = the dual was already valid).
  int changes() const {
    return degenerate_faces_flipped + degenerate_faces_removed + duplicate_faces_removed + nonmanifold_edge_faces_removed +
           inconsistent_faces_removed + nonmanifold_vertex_faces_removed +
           small_component_faces_removed + hole_faces_added + components_flipped;
  }
};

/// Repairs the faces of `mesh` in place (vertex rows are not changed; unreferenced vertices are
/// kept — compact them with remove_unreferenced_vertices). Returns what was done; check the result
/// with check_mesh() to know whether every guarantee holds.
RepairStats repair_mesh(TriangleMesh& mesh, const RepairParams& params);

}  // namespace rfeps::pipeline
