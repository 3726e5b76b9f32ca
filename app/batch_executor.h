#pragma once
/// \file batch_executor.h
/// The executor of `rfeps batch`: what one case does (batch/runner.h runs it).
///
/// Now: ground truth (built-in shape, mesh file with ABC or dihedral feature lines, or none for a
/// raw cloud) -> n area-uniform samples with exact normals -> Gaussian noise -> `input.ply`.
/// To be wired when the pipeline and evaluation land (marked WIRE below, in batch_executor.cpp):
/// consolidate (steps 1-5) -> `consolidated.ply`, reconstruct (steps 6-7) -> `mesh.ply` and
/// `feature_lines.obj`, evaluate -> result keys `metrics`, `ceiling`, `settings`, `mesh_health`
/// (issue 3), stage times under `times`. Bump kExecutorVersion when stages are added, so that
/// finished cases of an older executor are recomputed.

#include "batch/cases.h"
#include "app/pipeline_run.h"
#include "batch/runner.h"
#include "core/types.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace rfeps::app {

/// Recorded in every case.json; a finished case is reused only by the same version.
inline constexpr const char* kExecutorVersion = "pipeline-2";
/// Version of the `rfeps` consolidation's defaults (steps 1-5), appended to kExecutorVersion for
/// the cases that use it, so that changing those defaults recomputes exactly those cases.
/// 2: step 1 with feature-preserving neighbourhoods (denoise.filter_angle_deg 30, filter_source
/// denoised) and xi 0.01 with 30 L-BFGS iterations.
/// 3: step 1 orients with Patches (min_support 3, agglomerative patch signs) instead of MST.
/// 4: the noise-adaptive radius (neighbourhood.noisy_radius 3) and step 1's offsets capped at 6
/// estimated noise sigmas (denoise.max_offset_noise 6).
/// 5: the same defaults; steps 1 and 4 compute their gradients in another order (per-point 3x3
/// matrices in step 1). The results differ by floating-point round-off, which moves the outcome of
/// the fragile cases: the consolidation figures of the clean and 0.5% cube and block are the same to
/// 4 digits, but over the 56 RFEPS+RPD cases of builtin_and_cgal4 CGAL's part at 0.5% goes from CD
/// x1e4 7.31 to 0.28 (F1 0.633 -> 0.774) and wedge150 at 0.5% from F1 0.350 to 0.548; the others move
/// by up to 0.06 in EF1 and 0.04 in F1 (README, Results).
/// 6: step 1's final sharp normals and step 4's re-fit corrected for curvature
/// (denoise.sharp_curvature_f 30) and step 3's target chosen by the plane p_i lies on
/// (normal_regularization.pick plane).
/// 7: step 3's candidates from a ball of 1.5 r (normal_regularization.support_radius 1.5).
/// 8: step 2 admits corners to the edge zone (edge_zone.corner_targets), step 3 fits curved
/// targets (normal_regularization.curvature_f 100, curvature_radius 2.5) and step 5 fills the
/// gaps between edge points (edge_points.fill_gap_length 10, fill_spacing 1.4).
/// 9: step 1's Patches orientation checks the patch signs by ray parity
/// (denoise.patch_orientation.parity, pipeline/ray_parity.h).
/// 10: ... and signs the points of thin sheets, which the rays cannot decide, by their side of the
/// local mid-surface (parity.thin_sheets, pipeline/ray_parity.h).
/// 11: the robustness issue (20): edge points stay in their ball (edge_points.max_shift 1 r), ...
/// 12: outlier removal before step 0 (consolidation.outliers.mode auto, pipeline/outlier_removal.h;
/// issue 23): removes nothing or a handful of points of area-uniform inputs (at most 0.5% of the
/// built-in shapes at 1% noise).
/// 13: the working resolution before step 0 (neighbourhood.max_noise_ratio 0.6,
/// pipeline/resolution.h; issue 24): dense noisy inputs run on a random subset (of the 50K-point
/// development inputs, those whose estimate exceeds 0.6, mostly at 1% noise, keep 76% or more).
/// 14 (commit 9b02f24b, no results kept): 12's plane test replaced by one against robust planes
/// with a local noise bound; it lost 12's trimming of the noise tail (validation half at 0.5%
/// noise F1 0.722 -> 0.690, at 1% 0.559 -> 0.525).
/// 15 (not kept): the outlier removal's robust-plane test added to 12's tests, always on: rotor
/// at 0.5% lost its pass to 5 more points removed (docs/robustness.md).
/// 16: ... on only where the data has outliers (kOutlierPresence, pipeline/outlier_removal.h):
/// >= 95% of 5% uniform outliers on noise-free built-in shapes (was 84-95%), outliers near the
/// surface 67-84% (was 19-32%); outlier-free inputs as in 12.
inline constexpr const char* kRfepsConsolidationVersion = "rfeps-consolidation-16";
/// Version of the repair of the dual meshes (reconstruction rpd and rvd), appended to the
/// executor version of those cases. 2: boundary loops over 300 edges are ear-clipped instead of
/// CGAL's cubic hole filling (repair.max_cubic_loop_edges); unversioned before. 3: the sheet
/// fallback (reconstruction.sheet_fallback, pipeline/reconstruct.h; issue 20): where the noise could
/// have merged two sheets and the oriented surface bridges more than 5% of its area, the thickened
/// sheet's shell. 4: thin walls and slots widened to 3 cells for the base surface's indicator
/// function (reconstruction.base_surface.thin_width, pipeline/base_surface.h; issue 20).
inline constexpr const char* kDualRepairVersion = "dual-repair-4";
/// The executor version recorded for case `c`: kExecutorVersion, plus "/" and
/// kRfepsConsolidationVersion when `c` consolidates with rfeps, plus "/" and kDualRepairVersion
/// when it reconstructs with rpd or rvd.
std::string case_executor_version(const batch::Case& c);

/// Seed of the surface sampling of a case: the case seed itself, so `rfeps sample --seed S`
/// reproduces the same input cloud.
inline std::uint64_t sample_seed(std::uint64_t case_seed) { return case_seed; }
/// Seed of the Gaussian noise (the same derivation as `rfeps sample`).
inline std::uint64_t noise_seed(std::uint64_t case_seed) { return case_seed ^ 0x6e6f697365ULL; }

/// Ground truth and input of one case.
struct CaseInput {
  bool has_ground_truth = false;  ///< false for raw clouds
  TriangleMesh gt_mesh;           ///< ground-truth mesh in its own coordinates
  FeatureCurves gt_features;      ///< sharp feature curves of the ground truth
  std::string feature_source;     ///< "builtin", "abc_yml:<path>", "dihedral:<deg>" or "none"
  PointCloud cloud;               ///< the input cloud (noisy samples with clean normals, or the raw cloud)
  double noise_sigma = 0;         ///< absolute sigma = noise level x bbox diagonal (of the GT, or of the raw cloud)
  double seconds = 0;             ///< wall time of building the input
  nlohmann::json acquisition;     ///< with an acquisition variant: {name, spec, stats}; else null
};

/// Builds the ground truth and the input cloud of `c` and writes `<case_dir>/input.ply`
/// (positions and the exact sample normals; the pipeline config decides whether normals are used).
/// Shape: gt::make_shape. Mesh: read_mesh + gt::read_abc_features when the manifest gives
/// `features`, otherwise gt::load_ground_truth (an ABC .yml beside the mesh, else dihedral angles).
/// Cloud: read_point_cloud, all its points (n_points does not apply), noise relative to the
/// cloud's bounding-box diagonal. Throws IoError / InvalidInputError from the readers.
CaseInput prepare_case_input(const batch::Case& c, const std::string& case_dir);

/// The consolidation stage of one case with the case that computed it (what the executor's
/// per-worker memo holds).
struct SharedConsolidation {
  ConsolidationStage stage;
  std::string computed_in;  ///< id of the case that computed it
};
using ConsolidationMemo = batch::WorkerMemo<SharedConsolidation>;

/// Content key of the consolidation of `c`: FNV-1a 64 (16 hex digits) of the canonical JSON of
/// everything it depends on: the model identity (with file content hashes), n_points, noise,
/// seed, the consolidation method and the resolved `consolidation` config section. The
/// reconstruction method and section, the evaluation and the robustness/parameter-set names do
/// not enter (two cases that differ only there share one consolidation).
std::string consolidation_key(const batch::Case& c);

/// Runs one case (see the file comment) and returns its result object for case.json:
/// `input` (file, points, noise level and sigma, normals), `ground_truth` (source, vertex/face
/// counts, feature curves and length), `seeds` (sample, noise), `times` (seconds per stage),
/// `stages` (the stages that ran). No metrics until the evaluation is wired in.
/// With a `memo`, the consolidation is taken from it when this worker thread computed the same
/// consolidation_key last (else computed and stored); the result then carries
/// `consolidation_reuse` {key, reused, computed_in} and, for a reused stage, the times and counts
/// of the case that computed it (so `times.consolidation` is always the measured wall time of
/// the consolidation itself). The numbers are the same as without the memo.
nlohmann::json execute_case(const batch::Case& c, const std::string& case_dir, ConsolidationMemo* memo = nullptr);

/// Estimated cost of a case for balancing shards (batch::shard_indices), in seconds on one core at
/// the case's point count: `shared` = its consolidation (shared by the reconstructions of the same
/// input), `own` = input, reconstruction and evaluation. Per 50K points, the medians of the
/// measured case times of results/comparison_builtin_cgal4, robustness_dev and comparison_all32
/// (2 cores): consolidation rfeps 4.6 s, rimls 3.9, ear 34, none 0.1; reconstruction with its
/// evaluation rpd 8.2, gd 7.0, rimls 7.6, spr 3.5, rvd 3.5; other (external) methods 10. Linear in
/// the points; a raw cloud's count is estimated from its file size (24 bytes a point).
batch::CaseCost estimate_case_cost(const batch::Case& c);

/// execute_case with kExecutorVersion, for batch::run_batch, with a consolidation memo (a new one
/// when `memo` is null) and group_key = consolidation_key, so the cases of one consolidation run
/// on one worker in sequence and the consolidation is computed once per run of a batch (a
/// resumed batch recomputes it once for the cases of that key still to run), and cost =
/// estimate_case_cost.
batch::Executor make_case_executor(std::shared_ptr<ConsolidationMemo> memo = nullptr);

/// Throws InvalidInputError unless `name` is a built-in shape (used to validate manifests).
void check_builtin_shape(const std::string& name);

}  // namespace rfeps::app
