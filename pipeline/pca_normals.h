#pragma once
/// \file pca_normals.h
/// Initial normals of step 1 (paper Sec. 3.1, "Optimization details"): PCA of each r-ball, then
/// a consistent orientation by propagation along a minimum spanning tree of the neighbourhood
/// graph (Hoppe et al. 1992, the Riemannian-graph method PCL and Open3D implement), seeded in
/// each connected component at its topmost point; afterwards the component is flipped as a whole
/// when sum_i n_i . (p_i - centroid) < 0 (outward for closed shapes, by the divergence theorem).

#include "core/knn.h"
#include "core/types.h"
#include "pipeline/ray_parity.h"

#include <vector>

namespace rfeps::pipeline {

/// How the PCA normals are oriented.
enum class NormalOrientation {
  Mst,           ///< MST propagation of sign(n_i . n_j) (Hoppe et al.; needs no input normals)
  Patches,       ///< smooth patches joined by convexity votes across creases, orient_normals_patches()
  InputNormals,  ///< flip each PCA normal to agree with the given input normal (opt-in only)
};

/// How orient_normals_patches() turns the summed votes of adjacent patches into patch signs.
enum class PatchPropagation {
  SpanningTree,   ///< along a maximum spanning tree of |summed vote| from the largest patch
  Agglomerative,  ///< greedy signed agglomeration of clusters by their summed votes
};

/// Parameters of orient_normals_patches(). Not in the paper (which orients with PCL's MST method).
struct PatchOrientationParams {
  /// Region growing joins neighbours whose normal lines differ by at most this angle (degrees).
  double smooth_angle_deg = 10.0;
  /// ... and whose normal line differs from the patch seed's by at most this angle (degrees), so
  /// that a patch cannot creep around a crease through a band of blended normals.
  double patch_angle_deg = 20.0;
  /// Neighbours in different patches whose normal lines differ by more than this angle (degrees)
  /// vote by the convexity rule; closer ones vote by sign(n_i . n_j).
  double crease_angle_deg = 10.0;
  /// ... or by more than this multiple of the noise angle (the median angle between the normal
  /// lines of a point's own ball and of its best ball), whichever is larger: at a smooth seam the mean
  /// normals of the two sides differ by about the noise spread, since the patch tests sort the
  /// noisy normals (measured on the 1%-noise sphere: up to ~30 degrees).
  double crease_noise_factor = 2.0;
  /// A seam counts as a crease only between patches of at least this many points (smaller
  /// patches are noise fragments whose mean normals and convexity votes are unreliable).
  int min_crease_patch_points = 30;
  /// A point joins a growing patch only when at least min(min_support, patch size) members
  /// are linked to it (each link passing both angle tests); its orientation is the sign of the
  /// summed n_u . n_v of those links. 1 = any single link (the behaviour before
  /// rfeps-consolidation-3). Across a thin wall (~4-5 delta at 0.5% noise) step 1 pulls a few
  /// points of the two sides together, and single pairs with parallel normal lines then join
  /// both sides into one patch, one of them inward. Measured, flipped fraction of the step-1
  /// normals (n . g < -0.5) at 50K, seed 1, support 1 -> 3 (agglomerative): CGAL `part` 0.5%
  /// noise 0.219 -> 0.0045 (MST 0.014), 1% 0.21 -> 0.047 (MST 0.41); fandisk 0.5% 0.033 ->
  /// 0.0012 (MST 0.012), 1% 0.052 -> 0.0092 (MST 0.055); 4 gives the same figures, 6 is worse on
  /// `part` at 1% (0.135). Test: Orientation.PatchesKeepTheTwoSidesOfAThinPlateApart.
  int min_support = 3;
  /// Patch signs from the votes (step 3 of orient_normals_patches). Agglomerative (default):
  /// the spanning tree takes the single strongest link between two groups of patches, which can
  /// be one wrong vote of a mixed patch. Measured as for min_support (support 3), spanning tree
  /// -> agglomerative: `part` 0.5% 0.215 -> 0.0045, 1% 0.071 -> 0.047; fandisk 0.5% 0.0010 ->
  /// 0.0012, 1% 0.012 -> 0.0092.
  PatchPropagation propagation = PatchPropagation::Agglomerative;
  /// Step 3b, the ray-parity check of the patch signs (our addition, rfeps-consolidation-9).
  RayParityParams parity;
  /// Throws InvalidInputError unless 0 < smooth_angle_deg <= patch_angle_deg < 90,
  /// 0 <= crease_angle_deg < 90, crease_noise_factor >= 0 and min_crease_patch_points >= 1.
  void validate() const;
};

/// Result of orient_normals_patches().
struct PatchOrientationResult {
  /// #P by 3 oriented sharp normals (sharp_pca_normals of the input points): the orientation
  /// reference the other normals were oriented like.
  Points reference;
  std::vector<int> patch;  ///< #P smooth-patch index of each point
  int components = 0;      ///< connected components of the neighbourhood graph
  int patches = 0;         ///< smooth patches
  double noise_angle_deg = 0;  ///< median angle between the own-ball and best-ball normal lines
  ParityCheckResult parity;    ///< step 3b
  /// #P: 1 for the points step 3c signed as one of two sheets (a thin wall or slot), else 0.
  std::vector<std::uint8_t> two_sheets;
};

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

/// Orients `N` (#P by 3, unit, modified in place) consistently by MST propagation over `nb`
/// (edge weight 1 - |n_i . n_j|). Serial and deterministic. Returns the number of connected
/// components (each seeded independently).
int orient_normals_mst(const Points& P, const Neighbourhoods& nb, Points& N);

/// Orients `N` (#P by 3, unit, modified in place) consistently, robustly across sharp edges of
/// any dihedral angle. Reference normals are the sharp normals of P (face normals up to ~delta
/// from an edge) with, as anchor a_i, the centroid of the ball they were fitted to. Serial and
/// deterministic:
/// 1. smooth patches by region growing (seeds by increasing PCA residual, ties: lowest index):
///    a point joins when min(min_support, patch size) members are linked to it with normal lines
///    within smooth_angle_deg, its normal line is within patch_angle_deg of the seed's, and it is
///    oriented by the sign of the summed n_u . n_v of those links;
/// 2. every neighbour pair (i, j) in different patches A, B gives two votes for the relative
///    sign of A and B: the normal vote n_i . n_j, and the convexity vote: for oriented normals
///    s_i = (a_j - a_i) . n_i and s_j = (a_i - a_j) . n_j have the same sign (both < 0 across a
///    convex edge, both > 0 across a concave one) for any dihedral angle, so it is
///    sign(s_i s_j) min(|s_i|, |s_j|) / |a_i - a_j|. Both are summed per patch pair; the pair
///    is a crease, decided by the convexity sum, when both patches have at least
///    min_crease_patch_points points and the summed normals of the two sides differ (as lines)
///    by more than max(crease_angle_deg, crease_noise_factor x noise angle); otherwise the
///    normal sum decides (it fails across acute creases, where oriented normals are more than
///    90 degrees apart, which is why sign(n_i . n_j) propagation turns faces of thin wedges
///    inward; the convexity vote is noisier, and biased towards "flip" by noise on flat faces,
///    hence not used at smooth seams);
/// 3. patch signs: by greedy agglomeration (default; repeatedly merge the two adjacent clusters
///    of patches with the largest |summed vote between them|, flipping one when it is negative)
///    or along a maximum spanning tree of |summed votes| from the largest patch of each component
///    (PatchPropagation); then each component is flipped as a whole when
///    sum_i n_i . (p_i - centroid) < 0 (outward for closed shapes);
/// 3b. the ray-parity check (check_patch_signs, ray_parity.h; PatchOrientationParams::parity, our
///    addition in rfeps-consolidation-9; parity.enabled false = the orientation before it): rays along +n and
///    -n from up to rays_per_patch points of each patch, against discs of all points
///    (ray_parity.h), say whether n points out of the closed surface, independently of the other
///    patches' signs. A patch flips when at least `majority` of its decided points say inward;
///    a patch whose decided points split (minority >= mixed_fraction) joins two sheets, and each
///    of its points takes the sign its own rays give. Skipped when under min_decided_fraction of
///    the cast points are decided (an open surface). The votes and the patch signs above fail
///    across creases thinner than a ball (a 15-degree wedge, a plate under 5 delta at 0.5%
///    noise), where whole sheets come out inward; the rays see the two sheets wherever step 1
///    left them more than a gap apart. Measured (consolidation_figures, 50K, seed 7, step-1
///    normals, clear flips beyond 2 delta from the GT curves / flips no GT face within 2 delta
///    supports), off -> on: wedge150 at 0.5% 0.301 / 0.235 -> 0.115 / 0.057, wedge120 at 0.5%
///    0.0317 / 0.0149 -> 0.0272 / 0.0109, wedge30 0.0091 / 0.0038 -> 0.0088 / 0.0035; cube, block,
///    L-bracket, cylinder, sphere, wedge60 and wedge90, clean and at 0.5%, and the clean wedges
///    within 0.0001 (clean wedge30 0.0020 -> 0.0019). What is left lies where step 1 pulled the two sheets of a thin wedge within a gap
///    of each other (their denoised points' offsets across the sheets are then smaller than along
///    one sheet), which no ray can tell apart;
/// 3c. thin sheets (RayParityParams::thin_sheets, our addition in rfeps-consolidation-10; false =
///    rfeps-consolidation-9): there, a point whose rays cross nothing either way, whose input
///    neighbours spread about the mid-surface more than the cloud's do and which has two sheets
///    within 8 delta takes the side of the local mid-surface its input position (`input`, before
///    the denoising) lies on. Two noisy sheets a thickness t apart with noise sigma: a point is
///    nearer the sheet it came from with probability Phi(t / (2 sigma)), and the nearest face is
///    the most probable source, so the side of the mid-surface is the best sign the positions
///    give. Conditions and figures at RayParityParams::thin_sheets;
/// 4. each row of N is flipped to agree with its reference normal.
/// `delta`: the spacing that scales the parity check's discs and gap (0: average_spacing(P)).
/// `input`: #P by 3 positions before the denoising, for 3c (null: P).
/// Throws InvalidInputError on invalid parameters or when P, N, nb (or input) differ in size.
PatchOrientationResult orient_normals_patches(const Points& P, const Neighbourhoods& nb, Points& N,
                                              const PatchOrientationParams& params = {}, double delta = 0,
                                              const Points* input = nullptr);

/// Flips rows of `N` whose dot product with the matching row of `reference` is negative.
/// Throws InvalidInputError when the sizes differ.
void orient_normals_like(const Points& reference, Points& N);

}  // namespace rfeps::pipeline
