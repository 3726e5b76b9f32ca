#include "core/errors.h"
#include "core/normalize.h"

#include <gtest/gtest.h>

namespace rfeps {
namespace {

TEST(Normalize, UnitCubeAndUnitDiagonal) {
  Points P(2, 3);
  P << 1, 2, 3, 5, 4, 4;  // extents 4, 2, 1
  const Similarity cube = fit_normalization(P, Normalization::UnitCube);
  Points A = P;
  cube.apply(A);
  Eigen::Vector3d lo, hi;
  bounding_box(A, lo, hi);
  EXPECT_NEAR(hi.x() - lo.x(), 1.0, 1e-15);
  EXPECT_NEAR(lo.x(), -0.5, 1e-15);
  EXPECT_NEAR((lo + hi).norm(), 0.0, 1e-15);

  const Similarity diag = fit_normalization(P, Normalization::UnitDiagonal);
  Points B = P;
  diag.apply(B);
  EXPECT_NEAR(bounding_box_diagonal(B), 1.0, 1e-15);
  diag.invert(B);
  EXPECT_LT((B - P).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Normalize, ErrorsAndNames) {
  EXPECT_THROW(fit_normalization(Points(0, 3), Normalization::UnitCube), InvalidInputError);
  Points same(3, 3);
  same.setOnes();
  EXPECT_THROW(fit_normalization(same, Normalization::UnitDiagonal), InvalidInputError);
  EXPECT_EQ(parse_normalization(to_string(Normalization::UnitDiagonal)), Normalization::UnitDiagonal);
  EXPECT_THROW(parse_normalization("diag"), InvalidInputError);
}

}  // namespace
}  // namespace rfeps
