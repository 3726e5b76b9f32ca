#pragma once
/// \file rimls.h
/// RIMLS, robust implicit moving least squares (Oztireli, Guennebaud, Gross: "Feature preserving
/// point set surfaces based on non-linear kernel regression", Computer Graphics Forum 28(2),
/// 2009), implemented here (MeshLab, the usual host of RIMLS, is a GUI program; Debian 12's
/// meshlab 2020.09 package is not installed and its headless server is not used).
///
/// The implicit function (paper Sec. 4, Listing 1): with phi(d^2) = (1 - d^2/h^2)^4 on the ball
/// of radius h and the input's oriented normals n_j,
///   f(x) = sum_j w_j (x - p_j).n_j / sum_j w_j,
///   grad f(x) = (sum_j grad w_j (x - p_j).n_j - f sum_j grad w_j + sum_j w_j n_j) / sum_j w_j,
/// refitted a few times with robust weights w_j = alpha_j phi(|x - p_j|^2),
///   alpha_j = exp(-((f_j - f)/(sigma_r h))^2) exp(-(|n_j - grad f| / sigma_n)^2),
/// where f_j = (x - p_j).n_j (the first fit uses alpha = 1). f > 0 outside for outward normals.

#include "baselines/normals.h"
#include "core/types.h"

#include <Eigen/Core>

#include <cstddef>
#include <memory>

namespace rfeps::baselines {

/// Parameters of the RIMLS implicit function and of the projection onto it.
struct RimlsParams {
  /// Support radius h of phi, in units of delta. MeshLab scales its own per-point radius by
  /// 2 ("MLS - Filter scale"); 4 delta holds about 50 neighbours of a uniform sample.
  double h = 4;
  /// Normal-difference scale sigma_n of the robust weight (paper: 0.5 to 1.5; MeshLab "MLS -
  /// Sharpness" 0.75). Smaller = sharper features.
  double sigma_n = 0.75;
  /// Residual scale sigma_r of the robust weight in units of h (paper: 0.5 to 1.5); 0 disables
  /// the residual term, as MeshLab does by default.
  double sigma_r = 0;
  /// Maximum robust refitting iterations of one evaluation (MeshLab "MLS - Max fitting
  /// iterations": 3; paper: "usually converges within 3 to 4 iterations").
  int max_refit = 3;
  /// Refitting stops early when |grad f - previous grad f| < refit_tolerance (unitless).
  double refit_tolerance = 1e-3;
  /// Maximum projection steps x <- x - f grad f / |grad f|^2 (MeshLab "Projection - Max
  /// iterations": 15).
  int max_projection_iterations = 15;
  /// Projection stops when the step is shorter than projection_accuracy x h (MeshLab
  /// "Projection - Accuracy": 1e-4).
  double projection_accuracy = 1e-4;
  /// Normal estimation when the input normals are not used (the paper's PCA + orientation).
  NormalParams normals{};
  /// Use the cloud's own normals (required for reconstruction; optional for consolidation).
  bool use_input_normals = false;
  /// Throws InvalidInputError (naming the field) on out-of-range values.
  void validate() const;
};

/// The RIMLS function over one oriented point set. Evaluation is const and thread-safe.
class RimlsFunction {
 public:
  /// `P`, `N`: #P by 3 positions and unit normals; `h`: absolute support radius.
  /// Throws InvalidInputError on size mismatch, empty input or h <= 0.
  RimlsFunction(const Points& P, const Points& N, double h, const RimlsParams& params);
  ~RimlsFunction();
  RimlsFunction(const RimlsFunction&) = delete;
  RimlsFunction& operator=(const RimlsFunction&) = delete;

  /// f(x) and grad f(x); returns false (outputs untouched) when no point lies within h of x.
  bool eval(const Eigen::Vector3d& x, double& f, Eigen::Vector3d& grad) const;
  /// Projects x onto {f = 0}; returns false when an evaluation fails on the way (x is then the
  /// last good iterate). `iterations` receives the number of steps taken.
  bool project(Eigen::Vector3d& x, Eigen::Vector3d& normal, int& iterations) const;
  /// Signed value used far from the data: (x - p).n of the nearest input point p (its
  /// tangent-plane distance), so that the sign is defined everywhere.
  double far_value(const Eigen::Vector3d& x, double& nearest_distance) const;
  double h() const { return h_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double h_;
};

/// Output of rimls_consolidate.
struct RimlsConsolidationResult {
  PointCloud cloud;           ///< projected points with the normalized gradient as normal
  std::size_t failed = 0;     ///< points left in place (no neighbour within h)
  double delta = 0;           ///< spacing of the input
  double seconds = 0;         ///< wall time (normals included)
};

/// RIMLS consolidation: every input point projected onto the RIMLS surface of the input.
/// Throws InvalidInputError on an invalid cloud, too few points, missing normals when
/// use_input_normals is set, or bad params.
RimlsConsolidationResult rimls_consolidate(const PointCloud& in, const RimlsParams& params = {});

/// Parameters of rimls_reconstruct.
struct RimlsMeshParams {
  RimlsParams rimls{};  ///< the implicit function (input normals are always used)
  /// Grid cell edge, in units of delta (MeshLab's default grid of 200 cells along the bbox is
  /// about 0.6 delta at 50K points on a unit cube).
  double cell = 1.0;
  /// Empty margin around the points' bounding box, in cells (>= 2 keeps the surface closed).
  int margin = 3;
  /// Connected components with fewer faces than this fraction of the largest one are dropped
  /// (0 keeps all). The sharp RIMLS fit extends a face's plane a little past a convex edge, which
  /// leaves small closed bubbles a few spacings outside the edge; dropping whole components
  /// keeps the rest closed. Not part of RIMLS itself (a usual MeshLab clean-up step).
  double min_component_fraction = 0.01;
  /// Throws InvalidInputError on out-of-range values.
  void validate() const;
};

/// Output of rimls_reconstruct.
struct RimlsMeshResult {
  TriangleMesh mesh;                  ///< the zero set, triangles oriented towards f > 0
  Eigen::Vector3i grid{0, 0, 0};      ///< grid vertices along x, y, z
  std::size_t rimls_evaluations = 0;  ///< grid vertices evaluated with RIMLS (others: far_value)
  std::size_t dropped_components = 0; ///< small components removed (min_component_fraction)
  double delta = 0;                   ///< spacing of the input
  double seconds = 0;                 ///< wall time
};

/// RIMLS reconstruction: the zero set of f, sampled on a regular grid and extracted by marching
/// tetrahedra (six Kuhn tetrahedra per cell, consistent across cells, so the output is a
/// closed 2-manifold when the data lies inside the grid). Needs an oriented cloud: throws
/// InvalidInputError when `in` has no normals (use_input_normals is implied), too few points,
/// or params are bad, or when the grid would exceed 2^27 vertices.
RimlsMeshResult rimls_reconstruct(const PointCloud& in, const RimlsMeshParams& params = {});

}  // namespace rfeps::baselines
