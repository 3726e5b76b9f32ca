#pragma once
/// \file shapes.h
/// Built-in synthetic CAD models used as ground truth: closed 2-manifold triangle meshes,
/// outward oriented, fine enough for area-uniform sampling, each with its exact feature curves.

#include "core/types.h"

#include <string>
#include <vector>

namespace rfeps::gt {

/// A ground-truth model: the mesh and its sharp feature curves.
struct ShapeModel {
  std::string name;
  TriangleMesh mesh;
  FeatureCurves features;
};

/// Names accepted by make_shape: "cube", "block", "lbracket", "cylinder", "sphere",
/// "wedge30" ... "wedge150" (any "wedgeD" with D an integer dihedral angle in degrees, 30..150).
std::vector<std::string> shape_names();

/// Builds a built-in model. Throws InvalidInputError for an unknown name.
ShapeModel make_shape(const std::string& name);

/// Axis-aligned box [lo, hi] with `subdiv` segments per unit length along each edge.
ShapeModel make_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
/// A wedge (a prism whose cross-section is a triangle) with the given dihedral angle (degrees,
/// 30..150) at its sharp edge. Throws InvalidInputError outside that range.
ShapeModel make_wedge(double dihedral_deg);

}  // namespace rfeps::gt
