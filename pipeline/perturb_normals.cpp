#include "pipeline/perturb_normals.h"

#include "core/errors.h"
#include "core/random.h"

#include <cmath>
#include <random>
#include <vector>

namespace rfeps::pipeline {

void NormalPerturbationParams::validate() const {
  if (!(flip_fraction >= 0 && flip_fraction <= 1))
    throw InvalidInputError("perturbation.flip_fraction must be in [0,1]");
  if (!(tau >= 0) || !std::isfinite(tau)) throw InvalidInputError("perturbation.tau must be finite and >= 0");
}

std::size_t perturb_normals(Points& N, const NormalPerturbationParams& params) {
  params.validate();
  std::vector<char> flipped(static_cast<std::size_t>(N.rows()), 0);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    SplitMix64 rng(derive_seed(params.seed, 0x7065727475ULL, static_cast<std::uint64_t>(i)));
    if (rng.uniform() < params.flip_fraction) {
      N.row(i) *= -1.0;
      flipped[static_cast<std::size_t>(i)] = 1;
    }
    if (params.tau > 0) {
      std::normal_distribution<double> g(0.0, 1.0);
      Eigen::RowVector3d r;
      do {
        r << g(rng), g(rng), g(rng);
      } while (r.squaredNorm() < 1e-20);
      Eigen::RowVector3d m = N.row(i) + params.tau * r.normalized();
      if (m.squaredNorm() > 0) N.row(i) = m.normalized();
    }
  }
  std::size_t count = 0;
  for (char c : flipped) count += static_cast<std::size_t>(c);
  return count;
}

}  // namespace rfeps::pipeline
