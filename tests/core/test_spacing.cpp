#include "core/errors.h"
#include "core/knn.h"
#include "core/spacing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rfeps {
namespace {

// An m x m x m cubic grid of spacing h, row (i m + j) m + k at (i h, j h, k h).
Points cubic_grid(double h, int m) {
  Points P(m * m * m, 3);
  int r = 0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) P.row(r++) << i * h, j * h, k * h;
  return P;
}

// On an infinite square grid of spacing h the six nearest neighbours are 4 at h and 2 of the 4
// diagonal ones at h*sqrt(2) (ties broken arbitrarily): delta = h (4 + 2 sqrt 2) / 6.
// On a cubic grid the six nearest are the 6 axis neighbours: delta = h exactly.
TEST(Spacing, CubicGridInteriorIsExactlyH) {
  const double h = 0.01;
  const int m = 20;
  const Points P = cubic_grid(h, m);
  // Boundary points have fewer than 6 axis neighbours; check the closed form of the mean:
  // a point with a missing axis neighbour takes a diagonal (h sqrt 2) instead.
  double expected = 0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        int axis = 0;
        for (int c : {i, j, k}) axis += (c > 0) + (c < m - 1);
        expected += axis * h + (6 - axis) * h * std::sqrt(2.0);
      }
  expected /= 6.0 * m * m * m;
  EXPECT_NEAR(average_spacing(P), expected, 1e-12);
}

TEST(Spacing, SquareGridClosedForm) {
  const double h = 0.002;
  const int m = 200;
  Points P(m * m, 3);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) P.row(i * m + j) << i * h, j * h, 0.0;
  const double interior = h * (4 + 2 * std::sqrt(2.0)) / 6.0;
  // Boundary effects are O(1/m).
  EXPECT_NEAR(average_spacing(P), interior, interior * 0.03);
}

// max_queries: exact at or below the bound; above it the mean over every stride-th point, which on
// a cubic grid is the closed form over exactly those points.
TEST(Spacing, StridedMeanOverEveryStrideThPoint) {
  const double h = 0.01;
  const int m = 20;
  const Points P = cubic_grid(h, m);
  const KdTree tree(P);
  EXPECT_EQ(average_spacing(tree, 6, m * m * m), average_spacing(tree, 6));
  EXPECT_EQ(average_spacing(tree, 6, 0), average_spacing(tree, 6));
  const Eigen::Index stride = 3, n = m * m * m;  // 8000 points, at most 2667 queries: every 3rd
  double expected = 0;
  Eigen::Index count = 0;
  for (Eigen::Index t = 0; t * stride < n; ++t, ++count) {
    const Eigen::Index row = t * stride;
    const int i = static_cast<int>(row / (m * m)), j = static_cast<int>((row / m) % m), k = static_cast<int>(row % m);
    int axis = 0;
    for (int c : {i, j, k}) axis += (c > 0) + (c < m - 1);
    expected += axis * h + (6 - axis) * h * std::sqrt(2.0);
  }
  expected /= 6.0 * static_cast<double>(count);
  EXPECT_NEAR(average_spacing(tree, 6, 2667), expected, 1e-12);
}

TEST(Spacing, TooFewPointsThrows) {
  Points P(6, 3);
  P.setRandom();
  EXPECT_THROW(average_spacing(P), InvalidInputError);
  EXPECT_THROW(average_spacing(P, 0), InvalidInputError);
}

}  // namespace
}  // namespace rfeps
