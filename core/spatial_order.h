#pragma once
/// \file spatial_order.h
/// A cache-friendly processing order for point sets: points sorted along a Morton (Z-order)
/// space-filling curve, so that points close in space are close in memory. The per-point loops of
/// the pipeline walk each point's r-ball; on a randomly ordered input (white-noise samples, merged
/// scans) those neighbours are scattered over the whole array and, from about 10^5 points on, every
/// neighbour visit is a cache miss. The order changes memory layout only, never a result beyond
/// floating-point round-off of sums taken in another order.

#include "core/types.h"

#include <vector>

namespace rfeps {

/// Returns a permutation `order` of 0..#P-1 (order[k] = row of P visited k-th) that sorts the
/// points by the Morton code of their position quantized to 2^21 cells per axis of the bounding
/// box; ties keep the input order, so the result is deterministic. #P = 0 gives an empty order.
/// Throws InvalidInputError on NaN/Inf coordinates.
std::vector<int> morton_order(const Points& P);

/// The rows of `M` in the order `order` (result row k = M.row(order[k])). Empty `M` stays empty.
template <class Matrix>
Matrix permute_rows(const Matrix& M, const std::vector<int>& order) {
  if (M.rows() == 0) return M;
  Matrix out(static_cast<Eigen::Index>(order.size()), M.cols());
  for (std::size_t k = 0; k < order.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = M.row(order[k]);
  return out;
}

/// The inverse: result row order[k] = M.row(k), for the first order.size() rows of `M`.
template <class Matrix>
Matrix unpermute_rows(const Matrix& M, const std::vector<int>& order) {
  if (M.rows() == 0) return M;
  Matrix out(static_cast<Eigen::Index>(order.size()), M.cols());
  for (std::size_t k = 0; k < order.size(); ++k) out.row(order[k]) = M.row(static_cast<Eigen::Index>(k));
  return out;
}

}  // namespace rfeps
