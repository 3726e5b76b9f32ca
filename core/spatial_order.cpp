#include "core/spatial_order.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace rfeps {

namespace {

/// Spreads the low 21 bits of x so that there are two zero bits between consecutive bits.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

std::vector<int> morton_order(const Points& P) {
  const Eigen::Index n = P.rows();
  std::vector<int> order(static_cast<std::size_t>(n));
  if (n == 0) return order;
  if (!P.allFinite()) throw InvalidInputError("morton_order: the points contain NaN or Inf");
  const Eigen::RowVector3d lo = P.colwise().minCoeff();
  const double extent = (P.colwise().maxCoeff() - lo).maxCoeff();
  const double cells = 2097151.0;  // 2^21 - 1
  const double scale = extent > 0 ? cells / extent : 0.0;
  std::vector<std::pair<std::uint64_t, int>> key(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int c = 0; c < 3; ++c) {
      const double q = std::clamp(std::floor((P(i, c) - lo(c)) * scale), 0.0, cells);
      code |= spread_bits(static_cast<std::uint64_t>(q)) << c;
    }
    key[static_cast<std::size_t>(i)] = {code, static_cast<int>(i)};
  }
  std::sort(key.begin(), key.end());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

}  // namespace rfeps
