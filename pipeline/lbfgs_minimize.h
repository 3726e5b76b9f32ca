#pragma once
/// \file lbfgs_minimize.h
/// Internal to pipeline/ (included by denoise.cpp and refine_points.cpp only, since it pulls in
/// LBFGSpp): the one L-BFGS driver of steps 1 and 4. The objective is scaled by 1/f0 so that the
/// solver's tolerances are relative, and the best finite iterate is kept even when the line search
/// gives up.

#include "core/log.h"

#include <Eigen/Core>
#include <LBFGS.h>

#include <cmath>
#include <exception>
#include <limits>

namespace rfeps::pipeline::detail {

struct LbfgsOutcome {
  int iterations = 0;
  double objective_final = 0;  ///< unscaled objective at the returned x
};

/// L-BFGS memory (correction pairs) and the stopping rule of steps 1 and 4: the objective decreased
/// by less than this fraction over 3 iterations (the earlier parameters denoise.memory /
/// relative_tolerance and refine_points.memory / relative_tolerance; no setting was measured to
/// change a result: the iteration caps end the solves first on noisy input, and on clean input
/// the objective is near zero from the start).
constexpr int kLbfgsMemory = 6;
constexpr double kLbfgsRelativeTolerance = 1e-5;

/// Minimizes `obj(x, &g)` (value and gradient) from `x`, whose objective is `f0`; on return x is
/// the best finite iterate. Does nothing when max_iterations is 0 or f0 is not positive/finite.
/// `who` names the stage in the debug log when L-BFGS stops early.
template <class Objective>
LbfgsOutcome lbfgs_minimize(Objective& obj, Eigen::VectorXd& x, double f0, int max_iterations, const char* who) {
  LbfgsOutcome out;
  out.objective_final = f0;
  if (max_iterations <= 0 || !(f0 > 0) || !std::isfinite(f0)) return out;
  struct Scaled {
    Objective& obj;
    double scale;
    Eigen::VectorXd best_x;
    double best_f = std::numeric_limits<double>::infinity();
    double operator()(const Eigen::VectorXd& y, Eigen::VectorXd& g) {
      const double f = obj(y, &g) * scale;
      g *= scale;
      if (std::isfinite(f) && f < best_f && g.allFinite()) {
        best_f = f;
        best_x = y;
      }
      return f;
    }
  };
  LBFGSpp::LBFGSParam<double> lp;
  lp.m = kLbfgsMemory;
  lp.epsilon = 1e-10;
  lp.epsilon_rel = 0;
  lp.past = 3;
  lp.delta = kLbfgsRelativeTolerance;
  lp.max_iterations = max_iterations;
  lp.max_linesearch = 30;
  LBFGSpp::LBFGSSolver<double> solver(lp);
  Scaled so{obj, 1.0 / f0, x, 1.0};
  double fx = 0;
  try {
    out.iterations = solver.minimize(so, x, fx);
  } catch (const std::exception& e) {
    log_debug(who, ": L-BFGS stopped early: ", e.what());
  }
  x = so.best_x;
  out.objective_final = so.best_f * f0;
  return out;
}

}  // namespace rfeps::pipeline::detail
