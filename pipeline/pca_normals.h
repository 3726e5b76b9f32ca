#pragma once
/// \file pca_normals.h
/// Initial normals of step 1 (paper Sec. 3.1, "Optimization details"): PCA of each r-ball, then
/// a consistent orientation by propagation along a minimum spanning tree of the neighbourhood
/// graph (Hoppe et al. 1992, the Riemannian-graph method PCL and Open3D implement), seeded in
/// each connected component at its topmost point; afterwards the component is flipped as a whole
/// when sum_i n_i . (p_i - centroid) < 0 (outward for closed shapes, by the divergence theorem).

#include "core/knn.h"
#include "core/types.h"

#include <vector>

namespace rfeps::pipeline {

/// How the PCA normals are oriented.
enum class NormalOrientation {
  Mst,           ///< MST propagation (default; needs no input normals)
  InputNormals,  ///< flip each PCA normal to agree with the given input normal (opt-in only)
};

/// PCA normals: for each point the eigenvector of the smallest eigenvalue of the covariance of its
/// neighbourhood (centred at the neighbourhood centroid). `P`: #P by 3; `nb`: neighbourhoods of P.
/// Returns #P by 3 unit normals, not oriented. A neighbourhood with fewer than 3 points gives +z.
Points pca_normals(const Points& P, const Neighbourhoods& nb);

/// PCA normals with the residual of each fit: `residual[i]` = smallest eigenvalue / trace of the
/// covariance (0 for a perfect plane, 1/3 for isotropic scatter).
Points pca_normals(const Points& P, const Neighbourhoods& nb, std::vector<double>& residual);

/// Feature-preserving ("sharp") normals: each point takes the PCA normal of the best-fitting
/// neighbourhood that contains it, i.e. of the r-ball of the neighbour j in Neigh(p_i) (itself
/// included) with the smallest residual (ties: lowest index). Near a sharp edge, some neighbour's
/// ball usually lies entirely on one face, so the normal is a face normal instead of a blend
/// across the edge (the "shifted neighbourhood" idea of robust normal estimation). Balls are
/// symmetric (j in Neigh(i) iff i in Neigh(j)), so the chosen ball contains p_i. Within ~delta of
/// the edge line the chosen face may be the other one (both fit perfectly); these points are in
/// the edge zone, whose normals step 3 re-assigns. (Adding the distance of p_i to the candidate
/// plane to the score was measured worse on the clean cube: 95.3% vs 97.9% of edge points within
/// 0.1 delta.) Not oriented.
Points sharp_pca_normals(const Points& P, const Neighbourhoods& nb);

/// Orients `N` (#P by 3, unit, modified in place) consistently by MST propagation over `nb`
/// (edge weight 1 - |n_i . n_j|). Serial and deterministic. Returns the number of connected
/// components (each seeded independently).
int orient_normals_mst(const Points& P, const Neighbourhoods& nb, Points& N);

/// Flips rows of `N` whose dot product with the matching row of `reference` is negative.
/// Throws InvalidInputError when the sizes differ.
void orient_normals_like(const Points& reference, Points& N);

}  // namespace rfeps::pipeline
