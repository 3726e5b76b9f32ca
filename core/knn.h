#pragma once
/// \file knn.h
/// k-nearest and radius search over a point set (nanoflann k-d tree), used by every stage.
/// The nanoflann header is confined to knn.cpp.

#include "core/types.h"

#include <memory>
#include <vector>

namespace rfeps {

/// Neighbourhoods of all points in compressed-row form: the neighbours of point i are
/// `index[offset[i] .. offset[i+1])`, sorted by increasing distance, with squared distances `dist2`.
struct Neighbourhoods {
  std::vector<std::size_t> offset;  ///< #P+1 offsets
  std::vector<int> index;           ///< neighbour indices
  std::vector<double> dist2;        ///< squared distances, same layout as `index`

  std::size_t size() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::size_t count(std::size_t i) const { return offset[i + 1] - offset[i]; }
  const int* begin(std::size_t i) const { return index.data() + offset[i]; }
  const int* end(std::size_t i) const { return index.data() + offset[i + 1]; }
  const double* dist2_begin(std::size_t i) const { return dist2.data() + offset[i]; }
};

/// A static k-d tree over a copy of the given points. Queries are thread-safe (const).
class KdTree {
 public:
  /// Builds the tree. `P`: #P by 3 positions (may be empty: every query then returns nothing).
  explicit KdTree(const Points& P, int leaf_size = 10);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  Eigen::Index size() const;
  const Points& points() const;

  /// The k nearest points of q, nearest first (fewer when the set is smaller).
  /// Returns the number found. A point at q itself is included.
  int knn(const Eigen::Vector3d& q, int k, std::vector<int>& index, std::vector<double>& dist2) const;

  /// All points p with |p - q| <= r, nearest first (`sorted` false: in no particular order, for
  /// callers that only count or take order statistics of something else). Returns the number found.
  int radius(const Eigen::Vector3d& q, double r, std::vector<int>& index,
             std::vector<double>& dist2, bool sorted = true) const;

  /// The number of leading entries of a radius() result `dist2` (nearest first) that a query of
  /// radius r (not larger than that result's) would have returned: one wide query serves
  /// several nested balls.
  static std::size_t count_within(const std::vector<double>& dist2, double r);

  /// r-ball neighbourhoods of every indexed point (OpenMP over points).
  /// `include_self`: keep the point itself (distance 0) as its first neighbour.
  Neighbourhoods radius_all(double r, bool include_self) const;

  /// k nearest neighbours of every indexed point, excluding the point itself.
  Neighbourhoods knn_all(int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfeps
