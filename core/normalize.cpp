#include "core/normalize.h"

#include "core/errors.h"

namespace rfeps {

void Similarity::apply(Points& X) const {
  for (Eigen::Index i = 0; i < X.rows(); ++i) X.row(i) = (X.row(i) - center.transpose()) / scale;
}
void Similarity::invert(Points& X) const {
  for (Eigen::Index i = 0; i < X.rows(); ++i) X.row(i) = X.row(i) * scale + center.transpose();
}
void Similarity::apply(FeatureCurves& C) const {
  for (auto& c : C.curves) apply(c);
}
void Similarity::invert(FeatureCurves& C) const {
  for (auto& c : C.curves) invert(c);
}

Normalization parse_normalization(const std::string& s) {
  if (s == "none") return Normalization::None;
  if (s == "unit_cube") return Normalization::UnitCube;
  if (s == "unit_diagonal") return Normalization::UnitDiagonal;
  throw InvalidInputError("unknown normalization '" + s + "' (expected none, unit_cube or unit_diagonal)");
}

std::string to_string(Normalization n) {
  switch (n) {
    case Normalization::None: return "none";
    case Normalization::UnitCube: return "unit_cube";
    case Normalization::UnitDiagonal: return "unit_diagonal";
  }
  return "none";
}

void bounding_box(const Points& X, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  if (X.rows() == 0) throw InvalidInputError("bounding_box: empty point set");
  lo = X.colwise().minCoeff().transpose();
  hi = X.colwise().maxCoeff().transpose();
}

double bounding_box_diagonal(const Points& X) {
  Eigen::Vector3d lo, hi;
  bounding_box(X, lo, hi);
  return (hi - lo).norm();
}

Similarity fit_normalization(const Points& X, Normalization mode) {
  Similarity T;
  if (mode == Normalization::None) return T;
  Eigen::Vector3d lo, hi;
  bounding_box(X, lo, hi);
  T.center = 0.5 * (lo + hi);
  const double s = mode == Normalization::UnitCube ? (hi - lo).maxCoeff() : (hi - lo).norm();
  if (!(s > 0)) throw InvalidInputError("normalization: the bounding box has zero extent");
  T.scale = s;
  return T;
}

}  // namespace rfeps
