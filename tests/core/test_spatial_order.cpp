#include "core/errors.h"
#include "core/spatial_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

namespace rfeps {
namespace {

TEST(SpatialOrder, TheFourCornersOfASquareFollowTheZCurve) {
  Points P(4, 3);
  P << 1, 1, 0,  // Morton code 3 (x bit 0, y bit 1)
      0, 0, 0,   // 0
      0, 1, 0,   // 2
      1, 0, 0;   // 1
  EXPECT_EQ(morton_order(P), (std::vector<int>{1, 3, 2, 0}));
}

TEST(SpatialOrder, IsAPermutationThatKeepsTiesInInputOrderAndRoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Points P(2000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) << u(rng), u(rng), u(rng);
  P.row(7) = P.row(1500);  // a duplicate: same code, input order kept
  const std::vector<int> order = morton_order(P);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> id(2000);
  std::iota(id.begin(), id.end(), 0);
  EXPECT_EQ(sorted, id);
  const auto pos7 = std::find(order.begin(), order.end(), 7) - order.begin();
  const auto pos1500 = std::find(order.begin(), order.end(), 1500) - order.begin();
  EXPECT_EQ(pos1500, pos7 + 1);
  const Points Q = permute_rows(P, order);
  EXPECT_EQ((unpermute_rows(Q, order) - P).cwiseAbs().maxCoeff(), 0.0);
  // Locality: consecutive points are on average much closer than in the random input order.
  double random_gap = 0, sorted_gap = 0;
  for (Eigen::Index i = 1; i < P.rows(); ++i) {
    random_gap += (P.row(i) - P.row(i - 1)).norm();
    sorted_gap += (Q.row(i) - Q.row(i - 1)).norm();
  }
  EXPECT_LT(sorted_gap, 0.2 * random_gap);
}

TEST(SpatialOrder, EmptyDegenerateAndBadInput) {
  EXPECT_TRUE(morton_order(Points(0, 3)).empty());
  Points same = Points::Constant(5, 3, 0.25);  // zero extent
  EXPECT_EQ(morton_order(same), (std::vector<int>{0, 1, 2, 3, 4}));
  Points bad = Points::Zero(3, 3);
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(morton_order(bad), InvalidInputError);
}

}  // namespace
}  // namespace rfeps
