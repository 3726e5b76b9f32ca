#pragma once
/// \file types.h
/// Plain data types shared by every module: point clouds, triangle meshes, feature curves.
/// All positions are double precision, one point per row (row-major, so a row is contiguous).

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace rfeps {

/// #P by 3 positions (or normals), one per row.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 vertex indices into a Points matrix, counter-clockwise seen from outside.
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Per-point label of the consolidated set (written as the PLY vertex property `label`, uchar).
enum class PointLabel : std::uint8_t {
  OffEdge = 0,    ///< ordinary surface point
  EdgeZone = 1,   ///< classified into the edge zone by step 2 (paper Sec. 3.2)
  EdgePoint = 2,  ///< generated on a feature line by step 5 (paper eq. equa:6)
};

/// A point cloud. `N` is either empty (no normals) or has the same number of rows as `P`;
/// `labels` is either empty or has one entry per point.
struct PointCloud {
  Points P;                           ///< #P by 3 positions
  Points N;                           ///< #P by 3 unit normals, or 0 rows
  std::vector<std::uint8_t> labels;   ///< PointLabel values, or empty

  Eigen::Index size() const { return P.rows(); }
  bool has_normals() const { return N.rows() > 0; }
  bool has_labels() const { return !labels.empty(); }
  /// Throws InvalidInputError (naming `what`) when sizes disagree or a value is NaN/Inf.
  void validate(const std::string& what) const;
};

/// A triangle mesh: #V by 3 vertices, #F by 3 faces.
struct TriangleMesh {
  Points V;
  Faces F;
  /// Throws InvalidInputError (naming `what`) on NaN/Inf vertices or face indices out of range.
  void validate(const std::string& what) const;
};

/// Feature curves: polylines of 3D points. A closed curve repeats its first point at the end.
struct FeatureCurves {
  std::vector<Points> curves;
  std::size_t size() const { return curves.size(); }
  /// Total length of all polylines.
  double total_length() const;
};

}  // namespace rfeps
