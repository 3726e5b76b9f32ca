#pragma once
/// \file extrusion.h
/// Layered extrusion: a solid made of a stack of prisms along z, each with its own 2D profile
/// (outer loops and holes), meshed directly as one closed, outward-oriented 2-manifold. The
/// horizontal faces between two layers (where exactly one of them is solid) are triangulated
/// with a constrained Delaunay triangulation; walls are one quad (two triangles) per profile
/// edge and layer. Feature curves are known by construction: every horizontal boundary edge
/// (wall meets horizontal face) and the vertical edges at profile corners.

#include "gt/shapes.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rfeps::gt {

/// A closed 2D loop (the last point connects to the first; do not repeat it).
struct ProfileLoop {
  std::vector<Eigen::Vector2d> points;  ///< at least 3 distinct points
  std::vector<bool> corner;             ///< per point: the wall has a sharp vertical edge there
};

/// Polygon loop, every vertex a corner.
ProfileLoop polygon_loop(const std::vector<Eigen::Vector2d>& points);
/// Circle of `segments` points, no corners; the first point is at angle 0.
ProfileLoop circle_loop(const Eigen::Vector2d& center, double radius, int segments);

/// One prism of the stack: the region (even-odd fill of `loops`) between z_lo and z_hi.
/// Orientation of the loops is not needed: outer loops are made counter-clockwise and holes
/// clockwise from their nesting.
struct ExtrusionLayer {
  double z_lo = 0;
  double z_hi = 0;
  std::vector<ProfileLoop> loops;
};

/// Meshes the stack. Layers must be contiguous (layer i+1's z_lo equals layer i's z_hi) and
/// given bottom to top. Loops of one layer must not touch or cross each other. Where adjacent
/// layers share a wall the shared edges are matched (vertices lying on an edge of the adjacent
/// layer are inserted), so the stacked walls join without T-junctions. Shared profile points
/// must be bitwise identical. Throws InvalidInputError on empty or non-contiguous layers, short
/// loops, NaN coordinates, and on profiles that would make a non-manifold solid (an edge shared
/// by adjacent layers with opposite orientations, crossing loops).
ShapeModel extrude_layers(const std::string& name, std::vector<ExtrusionLayer> layers, int genus);

}  // namespace rfeps::gt
