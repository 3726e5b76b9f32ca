#pragma once
/// \file closest_point.h
/// Exact closest points on a triangle mesh. An Embree 3 BVH (rtcPointQuery with a closest-point
/// callback) finds the candidate triangles; every distance is computed in double precision from
/// the mesh's own double vertices, so the answer is exact up to double rounding although Embree
/// stores the BVH bounds in single precision. Embree is confined to closest_point.cpp.
/// Used by the `surface` distance mode and by OCD / OECD (METRICS.md).

#include "core/types.h"

#include <memory>
#include <string>
#include <vector>

namespace rfeps::eval {

/// The closest point of one query.
struct ClosestPoint {
  double distance = 0;                               ///< |q - point|
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< closest point on the mesh
  int face = -1;                                     ///< face that contains `point`
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();    ///< point = b0 V(F(face,0)) + b1 V(F(face,1)) + b2 V(F(face,2))
};

/// Closest points of many queries, one row / entry per query.
struct ClosestPoints {
  std::vector<double> distance;  ///< #Q distances
  Points point;                  ///< #Q by 3 closest points
  std::vector<int> face;         ///< #Q face indices
  Points bary;                   ///< #Q by 3 barycentric coordinates
};

/// Exact closest point of q on triangle (a, b, c) in double precision (Ericson, Real-Time
/// Collision Detection 5.1.5; degenerate triangles fall back to their three edges).
/// Returns the point; `bary` receives its barycentric coordinates.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& bary);

/// Exact closest point of q on segment [a, b]; `t` receives the parameter in [0,1].
Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b, double& t);

/// A BVH over a triangle mesh answering closest-point queries. Queries are const and
/// thread-safe. Zero-area faces take part in distances (as segments or points).
/// Ties (the closest point lies on an edge or vertex shared by several faces): without a
/// reference normal, a non-degenerate face is preferred, then the lowest index; with a reference
/// normal n, the face whose normal maximizes |n . n_f| among the faces within rounding
/// (relative 1e-9 in squared distance) of the minimum, so that the normal used for NC does not
/// depend on the face order. `distance` is always the exact minimum.
class ClosestPointIndex {
 public:
  /// Copies `mesh`. Throws InvalidInputError (naming `what`) on a mesh without faces, NaN/Inf
  /// vertices or face indices out of range; std::runtime_error when Embree fails.
  explicit ClosestPointIndex(const TriangleMesh& mesh, const std::string& what = "mesh");
  ~ClosestPointIndex();
  ClosestPointIndex(const ClosestPointIndex&) = delete;
  ClosestPointIndex& operator=(const ClosestPointIndex&) = delete;
  ClosestPointIndex(ClosestPointIndex&&) noexcept;
  ClosestPointIndex& operator=(ClosestPointIndex&&) noexcept;

  const TriangleMesh& mesh() const;
  /// #F by 3 unit face normals (zero rows for zero-area faces).
  const Points& face_normals() const;

  /// Closest point of one query (throws InvalidInputError when q is not finite).
  /// `normal`: optional reference normal for breaking ties (see the class comment).
  ClosestPoint query(const Eigen::Vector3d& q, const Eigen::Vector3d* normal = nullptr) const;

  /// Closest points of every row of Q (#Q by 3), OpenMP over the rows; results do not depend
  /// on the number of threads. `normals`: optional #Q by 3 reference normals for ties.
  /// Throws InvalidInputError when Q holds NaN/Inf or `normals` has another row count.
  ClosestPoints query_all(const Points& Q, const Points* normals = nullptr) const;

  /// Only the distances of every row of Q (same as query_all(Q).distance, less memory).
  std::vector<double> distances(const Points& Q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Brute-force reference: the closest point of q over all faces (O(#F)); used by tests.
ClosestPoint closest_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& q);

}  // namespace rfeps::eval
