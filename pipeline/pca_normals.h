#pragma once
/// \file pca_normals.h
/// Initial normals of step 1 (paper Sec. 3.1, "Optimization details"): PCA of each r-ball, the
/// feature-preserving ("sharp") normals of the best ball containing a point, and the quadric
/// height fields that correct them on curved faces. Their orientation is orient_normals.h.

#include "core/knn.h"
#include "core/types.h"

#include <Eigen/Core>

#include <vector>

namespace rfeps::pipeline {

/// PCA fit of every r-ball (the neighbourhood of each point): unit normals (rows of `N`, +z for
/// balls of fewer than 3 points or no spread), residuals (as in pca_normals) and, when `C` is
/// non-null, the ball centroids (rows of *C; the point itself for balls of fewer than 3 points);
/// when `variance` is non-null, the smallest eigenvalue of each ball's covariance (see
/// ball_plane_variance). Shared by the fits below and by orient_normals_patches' reference
/// normals and anchors.
void fit_balls(const Points& P, const Neighbourhoods& nb, Points& N, std::vector<double>& residual, Points* C,
               std::vector<double>* variance = nullptr);

/// Index of the best-fitting ball containing each point: the neighbour j of i (i included) with
/// the smallest `residual[j]` (ties: lowest index), see sharp_pca_normals.
std::vector<int> best_balls(const Neighbourhoods& nb, const std::vector<double>& residual);

/// PCA normals: for each point the eigenvector of the smallest eigenvalue of the covariance of its
/// neighbourhood (centred at the neighbourhood centroid). `P`: #P by 3; `nb`: neighbourhoods of P.
/// Returns #P by 3 unit normals, not oriented. A neighbourhood with fewer than 3 points gives +z.
Points pca_normals(const Points& P, const Neighbourhoods& nb);

/// PCA normals with the residual of each fit: `residual[i]` = smallest eigenvalue / trace of the
/// covariance (0 for a perfect plane, 1/3 for isotropic scatter).
Points pca_normals(const Points& P, const Neighbourhoods& nb, std::vector<double>& residual);

/// Smallest eigenvalue of the covariance (sum over the neighbourhood divided by its size, about
/// the centroid) of each neighbourhood: the variance across its PCA plane (as computed, so a
/// planar ball may give a round-off value just below 0); NaN for neighbourhoods of fewer than 3
/// points.
std::vector<double> ball_plane_variance(const Points& P, const Neighbourhoods& nb);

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
///
/// `curvature_f` > 0 (our deviation; 0 = the best ball's plane): on a curved face every ball
/// fits about equally well, so the best ball may be centred up to r from p_i, and its plane
/// normal is the surface normal there, off by up to r / R radians at curvature radius R
/// (measured on the clean 50K block, off-zone points of the round hole's and pocket's walls 4-6
/// delta from their rims: median 2.2, 95th percentile 9.4 degrees from the GT normal, against
/// 1.2 / 4.1 for the point's own ball). Then the best ball's points (at least 8) are fitted by a
/// quadric height field h(u,v) over its PCA frame, and where the quadric explains significantly
/// more than the plane, by the F statistic ((rss_plane - rss_quadric) / 3) / (rss_quadric /
/// (k - 6)) > curvature_f, the normal is that of the quadric at p_i, unless it tilts more than 45
/// degrees from the plane's (a ball bent over an edge, not a gentle curvature). Clean planes
/// (rss ~ 0) keep the plane's normal, and so does noise on a plane: F ~ F(3, k - 6) exceeds 30
/// with probability 3% at k = 8, 0.3% at k = 10 and under 1e-4 from k = 14 on (Monte Carlo).
/// Throws InvalidInputError unless curvature_f is finite and >= 0.
Points sharp_pca_normals(const Points& P, const Neighbourhoods& nb, double curvature_f = 0.0);

/// A quadric height field h(u,v) = x0 u^2 + x1 uv + x2 v^2 + x3 u + x4 v + x5 over the frame
/// (c; e1, e2, n) of a point set, c its centroid and n a given unit normal, in units of `scale`
/// (the largest distance from c). Shared by the curvature corrections of sharp_pca_normals and
/// of step 3's targets (NormalRegularizationParams::curvature_f).
struct HeightQuadric {
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), e1 = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero(),
                  n = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
  double scale = 0;
  /// The quadric explains significantly more than the best plane: k >= 8 points and the F
  /// statistic ((rss_plane - rss_quadric) / 3) / (rss_quadric / (k - 6)) above f_min, where
  /// rss_plane is the least-squares plane h = x3 u + x4 v + x5 (for a PCA frame, the PCA plane).
  /// A clean plane (rss_plane ~ 0) is never curved.
  bool curved = false;
  /// The quadric's unit normal above p (oriented like n); false when it tilts more than 45
  /// degrees from n (a set bent over an edge, not a gentle curvature) or the fit is not curved.
  bool normal_at(const Eigen::Vector3d& p, Eigen::Vector3d& out) const;
};

/// Fits a HeightQuadric to the rows `first..last` of `P` (indices) over the frame of unit `n`,
/// with the F-test threshold `f_min` (> 0).
HeightQuadric fit_height_quadric(const Points& P, const int* first, const int* last, const Eigen::Vector3d& n,
                                 double f_min);

}  // namespace rfeps::pipeline
