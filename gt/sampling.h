#pragma once
/// \file sampling.h
/// Area-uniform ("white noise") surface sampling with exact face normals, and Gaussian noise.
/// Sampling follows METRICS.md: pick a face with probability proportional to its area, (u,v)
/// uniform in [0,1]^2 reflected to (1-u,1-v) when u+v>1, p = A + u(B-A) + v(C-A).
/// Seeded and independent of the number of threads.

#include "core/types.h"

#include <cstdint>
#include <vector>

namespace rfeps::gt {

struct SurfaceSamples {
  Points P;               ///< #S by 3 positions on the mesh
  Points N;               ///< #S by 3 unit normals of the faces they came from
  std::vector<int> face;  ///< source face of each sample
};

/// `n` samples on `mesh`. Throws InvalidInputError on an empty mesh or zero total area.
/// Degenerate (zero-area) faces are never picked.
SurfaceSamples sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed);

/// Adds isotropic Gaussian noise with standard deviation `sigma` per coordinate to every row.
void add_gaussian_noise(Points& P, double sigma, std::uint64_t seed);

/// The paper's noise convention: sigma = level x bounding-box diagonal of `reference`
/// (e.g. level 0.005 for "0.5%").
double noise_sigma(double level, const Points& reference);

}  // namespace rfeps::gt
