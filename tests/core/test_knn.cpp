#include "core/knn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace rfeps {
namespace {

Points random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Points P(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) P(i, c) = u(rng);
  return P;
}

std::vector<std::pair<double, int>> brute(const Points& P, const Eigen::Vector3d& q) {
  std::vector<std::pair<double, int>> d;
  for (int i = 0; i < P.rows(); ++i) d.emplace_back((P.row(i).transpose() - q).squaredNorm(), i);
  std::sort(d.begin(), d.end());
  return d;
}

TEST(KdTree, KnnMatchesBruteForce) {
  const Points P = random_points(2000, 1);
  const KdTree tree(P);
  const Points Q = random_points(100, 2);
  std::vector<int> idx;
  std::vector<double> d2;
  for (int q = 0; q < Q.rows(); ++q) {
    const Eigen::Vector3d x = Q.row(q).transpose();
    ASSERT_EQ(tree.knn(x, 12, idx, d2), 12);
    const auto ref = brute(P, x);
    for (int k = 0; k < 12; ++k) {
      EXPECT_EQ(idx[k], ref[k].second);
      EXPECT_NEAR(d2[k], ref[k].first, 1e-14);
    }
  }
}

TEST(KdTree, RadiusMatchesBruteForce) {
  const Points P = random_points(3000, 3);
  const KdTree tree(P);
  const Points Q = random_points(100, 4);
  std::vector<int> idx;
  std::vector<double> d2;
  for (int q = 0; q < Q.rows(); ++q) {
    const Eigen::Vector3d x = Q.row(q).transpose();
    const double r = 0.05 + 0.003 * q;
    tree.radius(x, r, idx, d2);
    std::vector<int> ref;
    for (const auto& [d, i] : brute(P, x))
      if (d <= r * r) ref.push_back(i);
    EXPECT_EQ(idx, ref) << "query " << q;
    EXPECT_TRUE(std::is_sorted(d2.begin(), d2.end()));
    // Unsorted: the same points with the same distances, in some order.
    std::vector<int> uidx;
    std::vector<double> ud2;
    ASSERT_EQ(tree.radius(x, r, uidx, ud2, false), static_cast<int>(ref.size())) << "query " << q;
    std::vector<std::pair<int, double>> a, b;
    for (std::size_t k = 0; k < idx.size(); ++k) a.emplace_back(idx[k], d2[k]);
    for (std::size_t k = 0; k < uidx.size(); ++k) b.emplace_back(uidx[k], ud2[k]);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << "query " << q;
  }
}

TEST(KdTree, RadiusIncludesPointsExactlyOnTheSphere) {
  Points P(3, 3);
  P << 0, 0, 0, 0.5, 0, 0, 1, 0, 0;
  const KdTree tree(P);
  std::vector<int> idx;
  std::vector<double> d2;
  tree.radius(Eigen::Vector3d::Zero(), 0.5, idx, d2);
  EXPECT_EQ(idx, (std::vector<int>{0, 1}));
}

// count_within: the prefix of one wide query that a narrower query returns, on random points and
// on points exactly at the narrower radius.
TEST(KdTree, CountWithinMatchesANarrowerQuery) {
  const Points P = random_points(3000, 5);
  const KdTree tree(P);
  const Points Q = random_points(50, 6);
  std::vector<int> wide, narrow;
  std::vector<double> wd2, nd2;
  for (int q = 0; q < Q.rows(); ++q) {
    const Eigen::Vector3d x = Q.row(q).transpose();
    tree.radius(x, 0.3, wide, wd2);
    for (const double r : {0.0, 0.05, 0.1, 0.2, 0.3}) {
      tree.radius(x, r, narrow, nd2);
      const std::size_t k = KdTree::count_within(wd2, r);
      ASSERT_EQ(k, narrow.size()) << "query " << q << " r " << r;
      EXPECT_TRUE(std::equal(narrow.begin(), narrow.end(), wide.begin())) << "query " << q << " r " << r;
    }
  }
  Points S(3, 3);
  S << 0, 0, 0, 0.5, 0, 0, 1, 0, 0;
  const KdTree small(S);
  small.radius(Eigen::Vector3d::Zero(), 1.0, wide, wd2);
  EXPECT_EQ(KdTree::count_within(wd2, 0.5), 2u);  // the point at 0.5 included, as radius() does
  EXPECT_EQ(KdTree::count_within(wd2, 0.49), 1u);
}

TEST(KdTree, AllNeighbourhoodsExcludeOrPlaceSelfFirst) {
  const Points P = random_points(500, 5);
  const KdTree tree(P);
  const Neighbourhoods with = tree.radius_all(0.2, true);
  const Neighbourhoods without = tree.radius_all(0.2, false);
  const Neighbourhoods k = tree.knn_all(6);
  ASSERT_EQ(with.size(), 500u);
  for (std::size_t i = 0; i < 500; ++i) {
    ASSERT_GE(with.count(i), 1u);
    EXPECT_EQ(*with.begin(i), static_cast<int>(i));
    EXPECT_EQ(with.count(i), without.count(i) + 1);
    EXPECT_EQ(std::count(without.begin(i), without.end(i), static_cast<int>(i)), 0);
    EXPECT_EQ(k.count(i), 6u);
    EXPECT_EQ(std::count(k.begin(i), k.end(i), static_cast<int>(i)), 0);
  }
}

TEST(KdTree, DuplicatesAndEmptySets) {
  Points P(4, 3);
  P << 1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2;
  const KdTree tree(P);
  const Neighbourhoods k = tree.knn_all(2);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(k.count(i), 2u);
    EXPECT_EQ(std::count(k.begin(i), k.end(i), static_cast<int>(i)), 0);
  }
  const Neighbourhoods with = tree.radius_all(0.1, true);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(*with.begin(i), static_cast<int>(i));

  const KdTree empty{Points(0, 3)};
  std::vector<int> idx;
  std::vector<double> d2;
  EXPECT_EQ(empty.knn(Eigen::Vector3d::Zero(), 3, idx, d2), 0);
  EXPECT_EQ(empty.radius(Eigen::Vector3d::Zero(), 1.0, idx, d2), 0);
}

}  // namespace
}  // namespace rfeps
