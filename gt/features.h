#pragma once
/// \file features.h
/// Ground-truth feature curves of an arbitrary closed mesh: from dihedral angles, or from an
/// ABC-dataset feature file (`.yml`), and the loading of a mesh file as ground truth.

#include "core/types.h"

#include <array>
#include <string>
#include <vector>

namespace rfeps::gt {

/// Chains undirected edges (pairs of row indices into `V`) into polylines. A polyline runs
/// between vertices where the number of incident edges is not 2 (ends, junctions); edges left
/// over form closed loops, which repeat their first point at the end. Duplicate edges are
/// counted once. Deterministic: curves start at the lowest vertex index available.
/// Throws InvalidInputError when an index is out of range.
FeatureCurves chain_edges(const Points& V, const std::vector<std::array<int, 2>>& edges);

/// Sharp mesh edges: edges shared by exactly two non-degenerate faces whose normals make an
/// angle of more than `threshold_deg` degrees (0 = flat; default 30), chained into polylines
/// with chain_edges. Boundary and non-manifold edges are not features. When the two faces
/// traverse the edge in the same direction (inconsistent orientation) one normal is flipped.
/// `mesh`: V #V by 3, F #F by 3. Throws InvalidInputError on a bad mesh or a threshold outside
/// [0, 180).
FeatureCurves dihedral_features(const TriangleMesh& mesh, double threshold_deg = 30.0);

/// The undirected sharp edges used by dihedral_features (vertex index pairs, lower index first,
/// sorted).
std::vector<std::array<int, 2>> sharp_edges(const TriangleMesh& mesh, double threshold_deg = 30.0);

/// ABC-style feature file: a YAML document with a `curves:` sequence whose entries carry
/// `sharp: true|false` and `vert_indices: [...]` (indices into `mesh`'s vertices); other keys
/// (`type`, `vert_parameters`, ...) and the `surfaces:` section are ignored. Only sharp curves
/// with at least two vertices are returned, one polyline per curve, in file order.
/// Throws IoError when the file cannot be read, InvalidInputError naming the file, the line and
/// the problem on bad YAML, a missing `curves` key, a missing or non-boolean `sharp`, a missing
/// or non-integer `vert_indices` entry, or an index out of range.
FeatureCurves read_abc_features(const std::string& yml_path, const TriangleMesh& mesh);

/// Ground truth for a mesh file: the mesh, and its feature curves.
struct GroundTruth {
  TriangleMesh mesh;
  FeatureCurves features;
  std::string feature_source;  ///< "builtin", "abc_yml:<path>" or "dihedral:<deg>"
};

/// The ABC feature files that may sit beside `mesh_path`, in the order they are tried:
/// `<stem>.yml`, `<stem>.yaml`, and for ABC names `<id>_trimesh_<k>.<ext>` also
/// `<id>_features_<k>.yml`.
std::vector<std::string> abc_feature_candidates(const std::string& mesh_path);

/// Loads `mesh_path` with read_mesh (core/io.h); its features come from the first existing
/// file of abc_feature_candidates, otherwise from dihedral_features(mesh, threshold_deg).
/// Throws what read_mesh / read_abc_features throw, InvalidInputError on a bad threshold.
GroundTruth load_ground_truth(const std::string& mesh_path, double threshold_deg = 30.0);

}  // namespace rfeps::gt
