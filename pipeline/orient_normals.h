#pragma once
/// \file orient_normals.h
/// Orientation of step 1's PCA normals (paper Sec. 3.1, "Optimization details"): the paper's
/// propagation along a minimum spanning tree of the neighbourhood graph (Hoppe et al. 1992, the
/// Riemannian-graph method PCL and Open3D implement), seeded in each connected component at its
/// topmost point and flipped as a whole when sum_i n_i . (p_i - centroid) < 0 (outward for closed
/// shapes, by the divergence theorem); and our default, smooth patches joined by convexity votes
/// and checked by ray parity (orient_normals_patches).

#include "core/knn.h"
#include "core/types.h"
#include "pipeline/ray_parity.h"

#include <cstdint>
#include <vector>

namespace rfeps::pipeline {

/// How the PCA normals are oriented.
enum class NormalOrientation {
  Mst,           ///< MST propagation of sign(n_i . n_j) (Hoppe et al.; needs no input normals)
  Patches,       ///< smooth patches joined by convexity votes across creases, orient_normals_patches()
  InputNormals,  ///< flip each PCA normal to agree with the given input normal (opt-in only)
};

/// Parameters of orient_normals_patches(). Not in the paper (which orients with PCL's MST method).
/// Its patch growing (10 and 20 degrees), crease votes (10 degrees or twice the noise angle,
/// patches of at least 30 points), support (3 links) and the greedy agglomeration of the patch
/// signs are constants of orient_normals.cpp, with the measurements behind them.
struct PatchOrientationParams {
  /// Step 3b, the ray-parity check of the patch signs, and step 3c, the thin sheets (our
  /// additions in rfeps-consolidation-9 and 10/11).
  RayParityParams parity;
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

/// Orients `N` (#P by 3, unit, modified in place) consistently by MST propagation over `nb`
/// (edge weight 1 - |n_i . n_j|). Serial and deterministic. Returns the number of connected
/// components (each seeded independently).
int orient_normals_mst(const Points& P, const Neighbourhoods& nb, Points& N);

/// Orients `N` (#P by 3, unit, modified in place) consistently, robustly across sharp edges of
/// any dihedral angle. Reference normals are the sharp normals of P (face normals up to ~delta
/// from an edge) with, as anchor a_i, the centroid of the ball they were fitted to. Serial and
/// deterministic:
/// 1. smooth patches by region growing (seeds by increasing PCA residual, ties: lowest index):
///    a point joins when min(3, patch size) members are linked to it with normal lines within 10
///    degrees, its normal line is within 20 degrees of the seed's, and it is
///    oriented by the sign of the summed n_u . n_v of those links;
/// 2. every neighbour pair (i, j) in different patches A, B gives two votes for the relative
///    sign of A and B: the normal vote n_i . n_j, and the convexity vote: for oriented normals
///    s_i = (a_j - a_i) . n_i and s_j = (a_i - a_j) . n_j have the same sign (both < 0 across a
///    convex edge, both > 0 across a concave one) for any dihedral angle, so it is
///    sign(s_i s_j) min(|s_i|, |s_j|) / |a_i - a_j|. Both are summed per patch pair; the pair
///    is a crease, decided by the convexity sum, when both patches have at least
///    30 points and the summed normals of the two sides differ (as lines) by more than
///    max(10 degrees, 2 x the noise angle); otherwise the
///    normal sum decides (it fails across acute creases, where oriented normals are more than
///    90 degrees apart, which is why sign(n_i . n_j) propagation turns faces of thin wedges
///    inward; the convexity vote is noisier, and biased towards "flip" by noise on flat faces,
///    hence not used at smooth seams);
/// 3. patch signs by greedy agglomeration (repeatedly merge the two adjacent clusters of patches
///    with the largest |summed vote between them|, flipping one when it is negative); then each
///    component is flipped as a whole when
///    sum_i n_i . (p_i - centroid) < 0 (outward for closed shapes);
/// 3b. the ray-parity check (check_patch_signs, ray_parity.h; PatchOrientationParams::parity, our
///    addition in rfeps-consolidation-9; parity.enabled false = the orientation before it): rays along +n and
///    -n from up to 64 points of each patch, against discs of all points
///    (ray_parity.h), say whether n points out of the closed surface, independently of the other
///    patches' signs. A patch flips when at least 3/4 of its decided points say inward; a patch
///    whose decided points split (minority at least a fifth) joins two sheets, and each of its
///    points takes the sign its own rays give. Skipped when under half of the cast points are
///    decided (an open surface). The votes and the patch signs above fail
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
/// 3c. thin sheets (RayParityParams::thin_sheets, our addition; false = rfeps-consolidation-9):
///    where step 1 pulled the two sheets of a wall or a slot thinner than a ball together, a
///    point takes the side of the local mid-surface its input position (`input`, before the
///    denoising) lies on (a wall's sheets face away from it, a slot's towards it). Two noisy
///    sheets a thickness t apart with noise sigma: a point is nearer the sheet it came from with
///    probability Phi(t / (2 sigma)), and the nearest face is the most probable source, so the
///    side of the mid-surface is the best sign the positions give. Conditions and figures at
///    RayParityParams::thin_sheets; the points it signs are marked in PatchOrientationResult::two_sheets;
/// 4. each row of N is flipped to agree with its reference normal.
/// `delta`: the spacing that scales the parity check's discs and gap (0: average_spacing(P)).
/// `input`: #P by 3 positions before the denoising, for 3c (null: P).
/// Throws InvalidInputError when P, N, nb (or input) differ in size.
PatchOrientationResult orient_normals_patches(const Points& P, const Neighbourhoods& nb, Points& N,
                                              const PatchOrientationParams& params = {}, double delta = 0,
                                              const Points* input = nullptr);

/// Flips rows of `N` whose dot product with the matching row of `reference` is negative.
/// Throws InvalidInputError when the sizes differ.
void orient_normals_like(const Points& reference, Points& N);

}  // namespace rfeps::pipeline
