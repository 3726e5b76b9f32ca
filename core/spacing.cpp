#include "core/spacing.h"

#include "core/errors.h"
#include "core/knn.h"

#include <cmath>
#include <vector>

namespace rfeps {

double average_spacing(const Points& P, int k) {
  const KdTree tree(P);
  return average_spacing(tree, k);
}

double average_spacing(const KdTree& tree, int k, Eigen::Index max_queries) {
  const Eigen::Index n = tree.size();
  if (k < 1) throw InvalidInputError("average_spacing: k must be >= 1");
  if (n < k + 1)
    throw InvalidInputError("average_spacing: need at least " + std::to_string(k + 1) +
                            " points, got " + std::to_string(n));
  const Points& P = tree.points();
  // Every stride-th point (every point unless max_queries limits them).
  const Eigen::Index stride = max_queries > 0 && n > max_queries ? (n + max_queries - 1) / max_queries : 1;
  const Eigen::Index m = (n + stride - 1) / stride;
  // Per-point sums, then a serial reduction in index order: the result does not depend on the
  // number of threads.
  std::vector<double> sum(static_cast<std::size_t>(m), 0.0);
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (Eigen::Index t = 0; t < m; ++t) {
      const Eigen::Index i = t * stride;
      tree.knn(P.row(i).transpose(), k + 1, idx, d2);
      double s = 0;
      int used = 0;
      bool self_skipped = false;
      for (std::size_t j = 0; j < idx.size() && used < k; ++j) {
        if (!self_skipped && idx[j] == static_cast<int>(i)) {
          self_skipped = true;
          continue;
        }
        s += std::sqrt(d2[j]);
        ++used;
      }
      sum[static_cast<std::size_t>(t)] = s;
    }
  }
  double total = 0;
  for (double s : sum) total += s;
  return total / (static_cast<double>(m) * k);
}

}  // namespace rfeps
