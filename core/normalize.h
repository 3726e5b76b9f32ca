#pragma once
/// \file normalize.h
/// Similarity transforms x' = (x - center) / scale used to normalize inputs:
/// - the paper's convention: the bounding box fits [-0.5,0.5]^3 (longest side 1, centred);
/// - the evaluation's convention (METRICS.md): bounding-box centre at the origin, diagonal 1.
/// The transform is kept so that outputs can be written back in the input's frame.

#include "core/types.h"

#include <string>

namespace rfeps {

struct Similarity {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double scale = 1.0;  ///< x' = (x - center) / scale

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return (x - center) / scale; }
  Eigen::Vector3d invert(const Eigen::Vector3d& y) const { return y * scale + center; }
  /// In place on every row (normals are unaffected by a similarity with positive scale).
  void apply(Points& X) const;
  void invert(Points& X) const;
  void apply(FeatureCurves& C) const;
  void invert(FeatureCurves& C) const;
};

enum class Normalization {
  None,          ///< identity
  UnitCube,      ///< paper: bounding box into [-0.5,0.5]^3, longest side 1
  UnitDiagonal,  ///< evaluation: bounding-box diagonal 1, centre at origin
};

/// Parses "none", "unit_cube", "unit_diagonal"; throws InvalidInputError otherwise.
Normalization parse_normalization(const std::string& s);
std::string to_string(Normalization n);

/// Axis-aligned bounding box of the rows of X (throws InvalidInputError when X is empty).
void bounding_box(const Points& X, Eigen::Vector3d& lo, Eigen::Vector3d& hi);
double bounding_box_diagonal(const Points& X);

/// The transform that normalizes X by the given convention (throws on empty or zero-extent input).
Similarity fit_normalization(const Points& X, Normalization mode);

}  // namespace rfeps
