#pragma once
/// \file perturb_normals.h
/// Robustness experiments of the paper's limitation section (Sec. sec:limitation): randomly
/// reverse a fraction of the normals, or perturb every normal as n = (n + tau n_rand)/|n + tau n_rand|
/// with n_rand a random unit vector. Seeded, one random stream per point (thread-count independent).

#include "core/types.h"

#include <cstdint>

namespace rfeps::pipeline {

/// Where in the consolidation the perturbation is applied.
enum class PerturbationStage {
  None,              ///< no perturbation (default)
  BeforeEdgeZone,    ///< on the step-1 normals, before step 2
  BeforeEdgePoints,  ///< on the step-3 normals, before step 5 (the paper's Fig. FailureCase_normal)
};

struct NormalPerturbationParams {
  PerturbationStage stage = PerturbationStage::None;  ///< where to apply it
  double flip_fraction = 0.0;  ///< fraction of normals reversed, in [0,1] (paper: 0.05, 0.1, 0.2)
  double tau = 0.0;            ///< noise amplitude tau >= 0 (paper: 0.05, 0.1, 0.2)
  std::uint64_t seed = 1;      ///< random seed
  /// Throws InvalidInputError on flip_fraction outside [0,1] or tau < 0.
  void validate() const;
};

/// Applies the flips (each point independently with probability flip_fraction) and then the tau
/// noise to the unit normals `N` (#P by 3) in place. Returns the number of flipped normals.
std::size_t perturb_normals(Points& N, const NormalPerturbationParams& params);

}  // namespace rfeps::pipeline
