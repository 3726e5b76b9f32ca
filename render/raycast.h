#pragma once
/// \file raycast.h
/// First hits of a mesh along rays (Embree; only raycast.cpp includes it). RayCaster serves both the
/// renderer (parallel rays through the pixels of an orthographic camera, cast_rays) and the virtual
/// range scanner of acquisition/ (perspective rays from each sensor).

#include "core/types.h"
#include "render/render.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace rfeps::render {

/// Per ray: the hit face (-1: none), the barycentric (u, v) of the hit on (V[F(f,1)], V[F(f,2)]) and
/// the ray parameter t (in units of the ray's direction).
struct RayHits {
  std::vector<int> face;
  std::vector<double> u, v, t;
};

/// A mesh's BVH, built once. The vertices are stored in float relative to `relative_to` (pass a point
/// near the mesh, e.g. its bounding-box centre, so that float keeps the precision of parts far from
/// the origin); callers that need exact hit points recompute them in double from (face, u, v).
class RayCaster {
 public:
  explicit RayCaster(const TriangleMesh& mesh, const Eigen::Vector3d& relative_to = Eigen::Vector3d::Zero());
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;
  /// First hits of the rays origins.row(i) + t directions.row(i), t > 0 (OpenMP over the rays).
  RayHits first_hits(const Points& origins, const Points& directions) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What pixel (x, y) of `camera` sees of `mesh`: the face (-1 for none), the barycentric
/// coordinates (u, v) of the hit on (V[F(f,1)], V[F(f,2)]) and its depth from the image plane.
struct Hits {
  std::vector<int> face;
  std::vector<float> u, v, depth;
};
Hits cast_rays(const TriangleMesh& mesh, const Camera& camera);

}  // namespace rfeps::render
