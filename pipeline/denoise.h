#pragma once
/// \file denoise.h
/// Step 1 (paper Sec. 3.1, eq. `eq:denoise_init`): normal initialization and joint denoising.
///
///   min_{eps_i, n_i}  sum_i || M_i n_i ||^2 + xi sum_i eps_i^2,
///   M_i = sum_{p_j in Neigh(p_i)} (p'_i - p'_j)(p'_i - p'_j)^T,   p'_i = p_i + eps_i n_i,
///   n_i = (sin u_i cos v_i, sin u_i sin v_i, cos u_i),
///
/// started from eps = 0 and consistently oriented PCA normals, solved by L-BFGS (LBFGSpp) over
/// (eps_i / delta, u_i, v_i) with the analytic gradient. The objective is scaled by a positive
/// constant for the solver only (its minimizer is unchanged). By default (our deviation,
/// DenoiseParams::filter_angle_deg) the sums over Neigh(p_i) keep only the neighbours whose
/// normals agree with p_i's, and the start normals are feature-preserving ones; filter_angle_deg
/// = 0, xi = 0.1 and max_iterations = 10 give the equation above (configs/paper_step1.json).

#include "core/knn.h"
#include "core/types.h"
#include "pipeline/neighbourhood.h"
#include "pipeline/orient_normals.h"
#include "pipeline/pca_normals.h"

#include <Eigen/Core>

#include <vector>

namespace rfeps::pipeline {

/// How the two terms of eq:denoise_init are weighed against each other.
enum class DenoiseScaling {
  /// The paper's form, as written, in the paper's frame (input normalized to [-0.5,0.5]^3):
  /// ||M_i n_i||^2 has units length^4 and xi eps_i^2 length^2, so their balance depends on delta.
  Paper,
  /// Dimensionless form (our deviation, selectable): M_i / (|Neigh(p_i)| delta^2) and
  /// eps_i / delta, i.e. sum_i ||M_i n_i||^2 / (|N_i| delta^2)^2 + xi sum_i (eps_i/delta)^2,
  /// independent of the sampling density and of the length unit.
  Normalized,
};

struct DenoiseParams {
  /// xi of eq:denoise_init: balance between planarity and fidelity. Paper default 0.1; ours 0.01
  /// (our deviation, with the Normalized scaling and the feature filter below; xi = 0.1,
  /// filter_angle_deg = 0 and max_iterations = 10 give the paper's step 1 with our scaling).
  /// Measured over 7 models (cube, block, L-bracket, cylinder, sphere, fandisk, anchor; 50K points,
  /// seed 1, RFEPS + RPD, results/feature_filter_7models/summary.md), means of xi 0.1 / 10
  /// iterations / no filter vs these defaults: EF1 0.798 vs 0.807 clean, 0.491 vs 0.715 at 0.25%
  /// noise, 0.237 vs 0.393 at 0.5%, 0.184 vs 0.197 at 1%; at 0.5% F1 0.631 vs 0.730 and NC 0.801
  /// vs 0.895; at 1% F1 0.397 vs 0.461. Without the filter xi = 0.01 rounds clean edges (clean
  /// EF1 0.722).
  double xi = 0.01;
  /// Which form of eq:denoise_init is minimized (see DenoiseScaling). Default: Normalized (our
  /// deviation; Paper keeps the equation as written). Measured with `rfeps run`, 50K points,
  /// seed 1, evaluation of METRICS.md: at 0.5% noise Normalized gives block CD x1e4 0.213 vs
  /// 0.266, NC 0.845 vs 0.745, EF1 0.143 vs 0.058, and cube CD 0.229 vs 0.274, NC 0.827 vs 0.732,
  /// EF1 0.068 vs 0.035; clean it is equal or better (block EF1 0.635 vs 0.637, cube 0.636 vs
  /// 0.606), although the generated edge points of a clean cube lie less often within 0.1 delta
  /// of the true edge (the Paper form's residual is closer to pure PCA there).
  DenoiseScaling scaling = DenoiseScaling::Normalized;
  /// Orientation of the normals. The paper uses PCL's consistent orientation, i.e. Mst (the
  /// initial PCA normals are oriented, the later ones follow them). Patches (our deviation, the
  /// default since rfeps-consolidation-3; Mst restores the paper, configs/paper_step1.json sets
  /// it) orients the sharp normals of the denoised points instead (orient_normals_patches), after
  /// the optimization (eq:denoise_init is even in each n_i). Measured with consolidation_figures
  /// (50K, seed 7), clear flips that no GT face within 2 delta supports, mst -> patches: 0.5%
  /// noise cube 0.0045 -> 0.0000, block 0.0056 -> 0.0004, lbracket 0.0087 -> 0.0001, cylinder
  /// 0.0054 -> 0.0000, sphere 0.0081 -> 0.0000; 1% cube 0.025 -> 0.0006, block 0.036 -> 0.015,
  /// lbracket 0.18 -> 0.0017; wedges 30/90/120 clean 0.31-0.45 -> <= 0.0006. Both fail on
  /// wedge120 at 1% and wedge150 at 0.5% and 1% (~0.3-0.4); since rfeps-consolidation-9 a
  /// ray-parity check repairs much of that (PatchOrientationParams::parity: wedge150 at 0.5%
  /// 0.235 -> 0.057, see orient_normals_patches), and since rfeps-consolidation-10 its thin
  /// sheets sign the collapsed bands of the thin creases (RayParityParams::thin_sheets). End to end (13 models of
  /// builtin_and_cgal4 without the sphere, 50K, seed 1, RFEPS + RPD, means; results/
  /// paper_defaults_builtin_cgal4 before and after): F1 clean 0.782 -> 0.844, 0.25% 0.721 ->
  /// 0.793, 0.5% 0.624 -> 0.672, 1% 0.375 -> 0.431; EF1 0.596 -> 0.680, 0.483 -> 0.569, 0.202 ->
  /// 0.214, 0.050 -> 0.058; NC at 1% 0.746 -> 0.784. Sparse samples of small holes are its weak
  /// point: at 5K points and 0.5% noise the L-bracket's mounting holes close (`rfeps run`, sample
  /// seeds 1-3: genus 0, 1, 2 of 2; MST 2, 2, 2; at 8K and 10K points Patches gives 2, 2, 2).
  NormalOrientation orientation = NormalOrientation::Patches;
  /// Parameters of the Patches orientation (our addition; unused by the other methods).
  PatchOrientationParams patch_orientation;
  /// After the optimization, replace the normals by sharp (best-neighbourhood) PCA normals of the
  /// denoised points, oriented like the optimized ones (our deviation; false = the paper). The
  /// minimizer of ||M_i n_i||^2 blends the two face normals within r of an edge, which hides the
  /// edge from step 2 (Angle(n1,n2) stays below pi/6 at the edge) and tilts the tangent planes
  /// step 5 intersects. See sharp_pca_normals().
  bool sharp_normals = true;
  /// The curvature correction of step 1's final sharp normals and of the re-fit after step 4:
  /// sharp_pca_normals' curvature_f (our deviation; 0 = the best ball's plane). The filter normals
  /// of filter_angle_deg keep the plane: corrected there too, the clean rotor's RPD lost a blade
  /// (F1 0.644 -> 0.465, CD x1e4 1.4 -> 21.7) and CGAL's part at 0.5% its walls (F1 0.774 -> 0.612).
  /// Measured, clean 50K built-in shapes (consolidation_figures, seed 7, with
  /// normal_regularization.pick Plane), generated edge points within 0.1 delta of the GT curves,
  /// 0 -> 30: block 0.912 -> 0.941 (those along its round hole, pocket and slot rims 0.69 ->
  /// 0.82), L-bracket 0.933 -> 0.963, cube 0.982 -> 0.982, cylinder 0.995 -> 0.990, wedge60 0.924
  /// -> 0.924, wedge120 0.867 -> 0.864. End to end (RFEPS + RPD on the 14 models of
  /// builtin_and_cgal4, README Results) the means move within the round-off spread of one seed.
  double sharp_curvature_f = 30.0;
  /// Feature-preserving neighbourhoods for eq:denoise_init (our deviation; 0 = the paper, where
  /// every r-ball neighbour enters M_i). When > 0, p_j enters M_i only if the filter normals of
  /// p_i and p_j (unoriented) are
  /// within this angle (degrees), the Normalized scaling divides by the number of neighbours
  /// kept, and the optimization starts from the filter normals (oriented like the PCA ones)
  /// instead of the PCA normals, so that a clean piecewise-planar input is a minimizer (eps = 0).
  /// Without it
  /// the minimizer bends the two faces of a clean sharp edge towards each other (points within
  /// 0.5 delta of a clean cube edge move 0.20 delta off their face plane).
  /// Default 30 (= the pi/6 of eq:refinement's Neigh'); measured: see xi. The filter normals are,
  /// per point, the input's sharp normal where the sharp normal of a first, unfiltered solve of
  /// eq:denoise_init agrees with it within this angle, else the first solve's (the sharp normals
  /// of a noisy input alone exclude too many neighbours at 1% noise: CD x1e4 0.588 vs 0.489
  /// without the filter, xi 0.1); the first solve runs as many iterations as the second (10
  /// instead of 30 saved a third of step 1 but cost EF1 at 0.5%, 0.373 vs 0.393, and F1 at 1%,
  /// 0.429 vs 0.461, over the 7 models of xi).
  double filter_angle_deg = 30.0;
  /// Offsets bounded by the noise (our deviation; 0 = off, the paper; default 6 since
  /// rfeps-consolidation-4): after the optimization and the orientation, each |eps_i| is capped at
  /// max_offset_noise x sigma, sigma the noise estimated on the input's r-balls
  /// (estimate_noise_sigma), and the sharp normals are re-fitted to the capped points. On a clean
  /// input sigma ~ 0 and no point moves, where the optimization otherwise moves the points within r
  /// of an edge off their face (clean 50K cube: 0.04 delta on average, 0.18 delta at the 95th
  /// percentile, within 0.5 delta of an edge). Measured (consolidation_figures, 50K, seed 7,
  /// clean), generated edge points within 0.1 delta of the GT curves, off -> 6: cube 0.911 ->
  /// 0.976, block 0.885 -> 0.901, L-bracket 0.882 -> 0.919, cylinder 0.970 -> 0.989, wedge60 0.869
  /// -> 0.897, wedge120 0.815 -> 0.861; mean squared distance of the consolidated clean cube to the
  /// surface 3.1e-8 -> 4.6e-9. From 0.25% noise on the estimate is >= 0.3 delta and the cap (>= 1.8
  /// delta) did not bind on cube, block or wedge60 at 0.25-1% (identical figures). End to end
  /// (14 models of builtin_and_cgal4, clean, with noisy_radius 3; results/defaults4_study_builtin_cgal4/):
  /// EF1 0.703 -> 0.711, F1 0.850 -> 0.847, CD x1e4 0.116 -> 0.210 (rotor 0.33 -> 1.44, wedge150
  /// 0.23 -> 0.45: the two models whose step-1 orientation fails either way).
  double max_offset_noise = 6.0;
  /// Side-aware neighbourhoods (our deviation, rfeps-consolidation-11; false = the filter on normal
  /// lines above, as before). The filter of filter_angle_deg compares unoriented normal lines, so
  /// the two sheets of a wall thinner than the ball (or the two sides of a narrow slot), whose
  /// lines are parallel, enter each other's M_i, and eq:denoise_init pulls them onto their common
  /// mid-surface: a thin-walled part comes out as a solid. With side_aware, where the orientation
  /// found two sheets (PatchOrientationResult::two_sheets, step 3c), eq:denoise_init is solved
  /// again from the input positions with the same filter normals, signed as oriented, and between
  /// two such points the test on oriented normals, n_i . n_j >= cos(filter_angle_deg), which
  /// keeps the sheets apart (their normals are opposite). Elsewhere the test stays on the lines:
  /// a point whose sign alone is wrong (a few percent at 0.5% noise, near edges) would otherwise
  /// leave its neighbours' M_i and keep its noisy input position (measured at 0.25% noise, EF1
  /// lbracket 0.772 -> 0.696, wedge60 0.654 -> 0.528 with the oriented test everywhere). Without
  /// two-sheet points the second solve is skipped. Only with the Patches orientation.
  bool side_aware = true;
  /// L-BFGS iteration cap (0 = no optimization: PCA normals only). The paper gives no count.
  /// Measured on the 50K cube/block at 0.5% noise (default scaling): 10 iterations give a lower
  /// mean squared distance to the surface than 40 (3.83e-5 vs 4.16e-5 on the cube, 2.99e-5 vs
  /// 3.15e-5 on the block) in half the time, and the same clean-edge accuracy; with xi 0.01 and
  /// the feature filter, 30 (see xi).
  int max_iterations = 30;
  /// Throws InvalidInputError on xi < 0, a negative iteration count, filter_angle_deg outside
  /// [0, 90), or a negative or non-finite max_offset_noise or sharp_curvature_f.
  void validate() const;
};

struct DenoiseResult {
  Points P;                  ///< #P by 3 denoised positions p'_i = p_i + eps_i n_i
  Points N;                  ///< #P by 3 unit normals n_i
  std::vector<double> eps;   ///< offsets eps_i along n_i (input length unit)
  double noise_sigma = -1;   ///< the noise estimate of max_offset_noise (input length unit), else -1
  std::size_t offsets_capped = 0;  ///< offsets shortened by max_offset_noise
  int components = 0;        ///< connected components of the neighbourhood graph (orientation)
  /// The Patches orientation's smooth patches and its ray-parity check (PatchOrientationResult),
  /// for reports; zero (parity.ran false) for the other orientations.
  int patches = 0;
  ParityCheckResult parity;
  int iterations = 0;        ///< L-BFGS iterations
  double objective_initial = 0;  ///< value of the chosen form of eq:denoise_init at eps=0, PCA normals
  double objective_final = 0;    ///< its value at the result
};

/// The objective of eq:denoise_init as a function of x = (eps_0/delta, u_0, v_0, eps_1/delta, ...)
/// (3 #P entries), with its analytic gradient. Exposed for gradient checks and generic solvers.
/// `P`: #P by 3 positions; `nb`: neighbourhoods of P (kept fixed during the optimization).
class DenoiseObjective {
 public:
  /// `filter_normals` (#P by 3) are the normals of the filter_angle_deg test, |n_i . n_j| >=
  /// cos(filter_angle_deg); when null and the filter is on, sharp_pca_normals(P, nb) are used.
  /// `two_sheets` (#P, or null): between two points marked there the test is on the oriented
  /// filter normals, n_i . n_j >= cos(filter_angle_deg) (DenoiseParams::side_aware). Read in the
  /// constructor only.
  DenoiseObjective(const Points& P, const Neighbourhoods& nb, double delta, const DenoiseParams& params,
                   const Points* filter_normals = nullptr, const std::vector<std::uint8_t>* two_sheets = nullptr);
  /// f(x); when `grad` is non-null it receives df/dx (resized to 3 #P).
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd* grad);
  /// x for eps = 0 and the given unit normals (#P by 3).
  Eigen::VectorXd initial_x(const Points& N) const;
  /// Positions and normals encoded by x.
  void decode(const Eigen::VectorXd& x, Points& P_out, Points& N_out) const;

 private:
  const Points& P_;
  const Neighbourhoods& nb_;
  std::vector<std::size_t> rev_offset_;  // per point j: its range in rev_owner_
  std::vector<int> rev_owner_;           // the points i whose kept entries name j, in entry order
  double delta_;
  DenoiseParams params_;
  Eigen::RowVector3d origin_;  // q_ is relative to it (the centroid of P)
  Points n_, q_, gq_own_, gn_;
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> trig_;  // sin u, cos u, sin v, cos v
  // Per point i: the symmetric A_i = 2 c_i (n_i g_i^T + g_i n_i^T) (6 entries) and A_i q_i.
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> amat_;
  std::vector<unsigned char> keep_;  // per neighbourhood entry: enters M_i (filter_angle_deg)
  std::vector<double> kept_;         // per point: number of entries kept
  std::vector<double> f_;
};

/// Runs step 1 on `P` (#P by 3). `input_normals` (#P by 3 or empty) is used only when
/// params.orientation == InputNormals. Throws InvalidInputError on invalid parameters, a size
/// mismatch, or InputNormals without input normals. `noise_sigma` (input length unit) is the
/// noise estimate of max_offset_noise; < 0 estimates it from P and nb. `orientation_nb` (or
/// null: nb) are the neighbourhoods of the Mst or Patches orientation: consolidate() passes the
/// r-balls of 2 delta when the noise-adaptive radius switched nb to 3 delta (our deviation: with
/// 3 delta, balls reach across walls ~5 delta thick and one side comes out inward; measured on a
/// plate 4.8 delta thick at 0.5% noise, 20K points: inward fraction 0.458 with the 3-delta balls,
/// see Orientation.PatchesKeepTheTwoSidesOfAThinPlateApart).
DenoiseResult denoise(const Points& P, const Neighbourhoods& nb, double delta, const DenoiseParams& params,
                      const Points& input_normals = Points(), double noise_sigma = -1,
                      const Neighbourhoods* orientation_nb = nullptr);

/// Step 1 as consolidate() runs it on the neighbourhoods `nbr` of P: with their noise estimate,
/// and with their 2-delta balls (base_nb) for the orientation when the noise-adaptive radius
/// switched nb to 3 delta.
DenoiseResult denoise(const Points& P, const NeighbourhoodResult& nbr, const DenoiseParams& params,
                      const Points& input_normals = Points());

}  // namespace rfeps::pipeline
