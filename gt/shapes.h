#pragma once
/// \file shapes.h
/// Built-in synthetic CAD models used as ground truth: closed 2-manifold triangle meshes,
/// consistently outward oriented, with their exact feature curves (polylines along mesh edges;
/// closed curves repeat their first point). Flat faces use few large triangles (the sampler is
/// exact per triangle); curved parts are tessellated so that the chord error stays below
/// ShapeParams::chord_tolerance, which makes 100K-point area-uniform samples uniform on the
/// true surface up to that error.

#include "core/types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rfeps::gt {

/// A ground-truth model: the mesh, its sharp feature curves and its genus (by design).
struct ShapeModel {
  std::string name;
  TriangleMesh mesh;
  FeatureCurves features;
  int genus = 0;  ///< number of handles (through holes) of the closed surface
};

/// Tessellation of the built-in models.
struct ShapeParams {
  /// Largest distance between a curved surface and its triangles (chord error), in the model's
  /// units (models fit roughly the unit cube). Circles get 4*ceil(pi / (4 acos(1 - tol/r)))
  /// segments; the sphere is subdivided until its deviation is below it.
  double chord_tolerance = 5e-5;
  /// Throws InvalidInputError unless 0 < chord_tolerance <= 0.01.
  void validate() const;
};

/// Names accepted by make_shape: "cube", "block", "lbracket", "cylinder", "sphere" and
/// representative wedges "wedge30", "wedge60", "wedge90", "wedge120", "wedge150"
/// (make_shape accepts any "wedgeD" with D a dihedral angle in degrees in [30, 150]).
std::vector<std::string> shape_names();

/// Builds a built-in model:
/// - "cube": [-0.5,0.5]^3, 12 triangles, 12 straight feature curves;
/// - "block": 1 x 0.6 x 0.5 block with two steps, a groove across the top, a U-slot with a
///   rounded end, a blind round pocket and a round through hole (genus 1);
/// - "lbracket": L-bracket 1 x 0.6 x 1 with two round mounting holes in its base (genus 2);
/// - "cylinder": radius 0.5, height 1, axis z; smooth side, two circular feature curves;
/// - "sphere": radius 0.5 (geodesic sphere), no features;
/// - "wedgeD": see make_wedge.
/// Throws InvalidInputError for an unknown name, a wedge angle out of range or bad params.
ShapeModel make_shape(const std::string& name, const ShapeParams& params = {});

/// Axis-aligned box [lo, hi] whose faces are regular grids of `segments` x `segments` quads
/// (two triangles each); features: its 12 edges. Throws InvalidInputError unless lo < hi
/// componentwise and segments >= 1.
ShapeModel make_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int segments = 1);

/// A wedge: a prism along z (length 1) whose cross-section is an isosceles triangle with apex
/// angle `dihedral_deg` (degrees, [30, 150]); the interior dihedral angle at the apex edge
/// (the line x = 0, y = max y) is `dihedral_deg`, i.e. the face normals there make an angle of
/// 180 - dihedral_deg. The cross-section's larger extent is 1. Throws InvalidInputError
/// outside [30, 150].
ShapeModel make_wedge(double dihedral_deg);

/// Sphere of radius `radius` centred at the origin: an icosahedron subdivided until the
/// distance between the sphere and any triangle is below `chord_tolerance`. Throws
/// InvalidInputError unless radius > 0 and chord_tolerance >= 4e-6 x radius.
ShapeModel make_sphere(double radius, double chord_tolerance);

/// Number of segments (a multiple of 4, at least 8) for a circle of radius `radius` so that its
/// chord error is at most `chord_tolerance`.
int circle_segments(double radius, double chord_tolerance);

}  // namespace rfeps::gt
