#pragma once
/// \file raycast.h
/// First hits of a mesh along parallel rays (Embree; only raycast.cpp includes it).

#include "core/types.h"
#include "render/render.h"

#include <vector>

namespace rfeps::render {

/// What pixel (x, y) of `camera` sees of `mesh`: the face (-1 for none), the barycentric
/// coordinates (u, v) of the hit on (V[F(f,1)], V[F(f,2)]) and its depth from the image plane;
/// OpenMP over rows.
struct Hits {
  std::vector<int> face;
  std::vector<float> u, v, depth;
};
Hits cast_rays(const TriangleMesh& mesh, const Camera& camera);

}  // namespace rfeps::render
