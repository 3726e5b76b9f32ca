#pragma once
/// \file features.h
/// Ground-truth feature curves of an arbitrary closed mesh.

#include "core/types.h"

#include <string>

namespace rfeps::gt {

/// Sharp mesh edges: edges whose dihedral angle deviates from flat (angle between the two face
/// normals) by more than `threshold_deg` (default 30 degrees), chained into polylines.
/// Boundary and non-manifold edges are not features.
FeatureCurves dihedral_features(const TriangleMesh& mesh, double threshold_deg = 30.0);

/// ABC-style feature file: a YAML with `curves:` entries, each with `sharp: true|false` and
/// `vert_indices: [...]` into `mesh`'s vertices. Only sharp curves are returned.
/// Throws IoError / InvalidInputError naming the file on a missing file, bad syntax or
/// out-of-range index.
FeatureCurves read_abc_features(const std::string& yml_path, const TriangleMesh& mesh);

/// Ground truth for a mesh file: the mesh, and its feature curves from an ABC `.yml` beside it
/// (same stem, `.yml`) when one exists, from dihedral angles otherwise.
struct GroundTruth {
  TriangleMesh mesh;
  FeatureCurves features;
  std::string feature_source;  ///< "builtin", "abc_yml:<path>" or "dihedral:<deg>"
};
GroundTruth load_ground_truth(const std::string& mesh_path, double threshold_deg = 30.0);

}  // namespace rfeps::gt
