#include "core/types.h"

#include "core/errors.h"

#include <cmath>

namespace rfeps {

namespace {
bool all_finite(const Points& X) { return X.allFinite(); }
}  // namespace

void PointCloud::validate(const std::string& what) const {
  if (N.rows() != 0 && N.rows() != P.rows())
    throw InvalidInputError(what + ": " + std::to_string(N.rows()) + " normals for " +
                            std::to_string(P.rows()) + " points");
  if (!labels.empty() && static_cast<Eigen::Index>(labels.size()) != P.rows())
    throw InvalidInputError(what + ": " + std::to_string(labels.size()) + " labels for " +
                            std::to_string(P.rows()) + " points");
  if (!all_finite(P)) throw InvalidInputError(what + ": NaN or Inf in point coordinates");
  if (!all_finite(N)) throw InvalidInputError(what + ": NaN or Inf in normals");
  for (auto l : labels)
    if (l > static_cast<std::uint8_t>(PointLabel::EdgePoint))
      throw InvalidInputError(what + ": label " + std::to_string(l) + " is not 0, 1 or 2");
}

void TriangleMesh::validate(const std::string& what) const {
  if (!all_finite(V)) throw InvalidInputError(what + ": NaN or Inf in vertex coordinates");
  const Eigen::Index nv = V.rows();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (F(f, c) < 0 || F(f, c) >= nv)
        throw InvalidInputError(what + ": face " + std::to_string(f) + " has vertex index " +
                                std::to_string(F(f, c)) + " out of range [0, " +
                                std::to_string(nv) + ")");
}

double FeatureCurves::total_length() const {
  double L = 0;
  for (const auto& c : curves)
    for (Eigen::Index i = 1; i < c.rows(); ++i) L += (c.row(i) - c.row(i - 1)).norm();
  return L;
}

}  // namespace rfeps
