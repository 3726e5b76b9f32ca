#pragma once
/// \file spacing.h
/// The average point spacing delta of the paper (footnote 1 of Sec. 3.1).

#include "core/types.h"

namespace rfeps {

class KdTree;

/// delta = mean of the distances from every point to its `k` nearest other points (the paper uses
/// k = 6: "find the nearest six neighbors for each point ... average the 6n distance values").
/// Throws InvalidInputError when the set has fewer than k+1 points.
double average_spacing(const Points& P, int k = 6);
/// The same with a prebuilt tree over P. `max_queries` > 0: above that many points, the mean over
/// every ceil(#P / max_queries)-th point (an estimate for large clouds; exact below).
double average_spacing(const KdTree& tree, int k = 6, Eigen::Index max_queries = 0);

}  // namespace rfeps
