#pragma once
/// \file feature_lines.h
/// Feature lines of the reconstructed mesh: polylines formed by mesh edges whose two endpoints are
/// edge points (label 2, paper eq. equa:6) and whose dihedral angle lies in a window.

#include "core/types.h"

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// Parameters of the feature-line extraction.
struct FeatureLineParams {
  /// Smallest dihedral angle (degrees) between the two faces of a feature edge: 180 = flat,
  /// 90 = a cube edge. Edges sharper than this (folds) are rejected. The paper supports [30, 150].
  double dihedral_min_deg = 15.0;
  /// Largest dihedral angle (degrees); flatter edges between edge points are not features.
  double dihedral_max_deg = 165.0;
  /// Throws InvalidInputError naming the offending field.
  void validate() const;
};

/// Feature polylines of `mesh`. `is_edge_point[v]` tells whether vertex v is an edge point.
/// Polylines run between vertices where the feature graph does not have degree 2 (corners, ends);
/// closed loops repeat their first point. Only edges with exactly two faces are considered.
/// \throws InvalidInputError when is_edge_point has the wrong size or the parameters are bad.
FeatureCurves extract_feature_lines(const TriangleMesh& mesh, const std::vector<char>& is_edge_point,
                                    const FeatureLineParams& params);

}  // namespace rfeps::pipeline
