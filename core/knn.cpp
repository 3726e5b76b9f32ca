#include "core/knn.h"

#include "core/errors.h"

#include <nanoflann.hpp>

#include <algorithm>

namespace rfeps {

namespace {

struct PointsAdaptor {
  const Points* P;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(P->rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*P)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d)); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                                 PointsAdaptor, 3, int>;

}  // namespace

struct KdTree::Impl {
  Points P;
  PointsAdaptor adaptor;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(const Points& P, int leaf_size) : impl_(std::make_unique<Impl>()) {
  if (leaf_size < 1) throw InvalidInputError("KdTree: leaf_size must be >= 1");
  impl_->P = P;
  impl_->adaptor.P = &impl_->P;
  impl_->tree = std::make_unique<Tree>(3, impl_->adaptor,
                                       nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(leaf_size)));
  if (P.rows() > 0) impl_->tree->buildIndex();
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

Eigen::Index KdTree::size() const { return impl_->P.rows(); }
const Points& KdTree::points() const { return impl_->P; }

int KdTree::knn(const Eigen::Vector3d& q, int k, std::vector<int>& index,
                std::vector<double>& dist2) const {
  index.clear();
  dist2.clear();
  if (k <= 0 || impl_->P.rows() == 0) return 0;
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), static_cast<std::size_t>(impl_->P.rows()));
  index.resize(kk);
  dist2.resize(kk);
  const double qq[3] = {q.x(), q.y(), q.z()};
  const std::size_t found = impl_->tree->knnSearch(qq, kk, index.data(), dist2.data());
  index.resize(found);
  dist2.resize(found);
  return static_cast<int>(found);
}

namespace {
// nanoflann's L2 adaptor compares squared distances and its result set keeps d < r^2; nudged by
// one ulp-scale so that points exactly at distance r are kept (|p - q| <= r).
double search_radius2(double r) { return r * r * (1.0 + 1e-12); }
}  // namespace

std::size_t KdTree::count_within(const std::vector<double>& dist2, double r) {
  return static_cast<std::size_t>(std::lower_bound(dist2.begin(), dist2.end(), search_radius2(r)) - dist2.begin());
}

int KdTree::radius(const Eigen::Vector3d& q, double r, std::vector<int>& index,
                   std::vector<double>& dist2, bool sorted) const {
  index.clear();
  dist2.clear();
  if (r < 0 || impl_->P.rows() == 0) return 0;
  thread_local std::vector<std::pair<int, double>> hits;
  hits.clear();
  const double qq[3] = {q.x(), q.y(), q.z()};
  const double r2 = search_radius2(r);
  impl_->tree->radiusSearch(qq, r2, hits, nanoflann::SearchParams(32, 0.f, sorted));
  index.reserve(hits.size());
  dist2.reserve(hits.size());
  for (const auto& h : hits) {
    index.push_back(h.first);
    dist2.push_back(h.second);
  }
  return static_cast<int>(hits.size());
}

namespace {

template <class Query>
Neighbourhoods gather_all(Eigen::Index n, Query&& query) {
  Neighbourhoods nb;
  std::vector<std::vector<int>> idx(static_cast<std::size_t>(n));
  std::vector<std::vector<double>> d2(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(dynamic, 256)
  for (Eigen::Index i = 0; i < n; ++i) query(i, idx[static_cast<std::size_t>(i)], d2[static_cast<std::size_t>(i)]);
  nb.offset.resize(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i)
    nb.offset[static_cast<std::size_t>(i) + 1] = nb.offset[static_cast<std::size_t>(i)] + idx[static_cast<std::size_t>(i)].size();
  nb.index.resize(nb.offset.back());
  nb.dist2.resize(nb.offset.back());
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    std::copy(idx[s].begin(), idx[s].end(), nb.index.begin() + static_cast<std::ptrdiff_t>(nb.offset[s]));
    std::copy(d2[s].begin(), d2[s].end(), nb.dist2.begin() + static_cast<std::ptrdiff_t>(nb.offset[s]));
  }
  return nb;
}

}  // namespace

Neighbourhoods KdTree::radius_all(double r, bool include_self) const {
  const Points& P = impl_->P;
  return gather_all(P.rows(), [&](Eigen::Index i, std::vector<int>& idx, std::vector<double>& d2) {
    radius(P.row(i).transpose(), r, idx, d2);
    if (!include_self) {
      // Remove the query point itself (it sorts first unless duplicates tie with it).
      for (std::size_t k = 0; k < idx.size(); ++k)
        if (idx[k] == static_cast<int>(i)) {
          idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
          d2.erase(d2.begin() + static_cast<std::ptrdiff_t>(k));
          break;
        }
    } else if (!idx.empty() && idx[0] != static_cast<int>(i)) {
      // Duplicates of p_i may tie at distance 0: put p_i itself first.
      for (std::size_t k = 1; k < idx.size(); ++k)
        if (idx[k] == static_cast<int>(i)) {
          std::swap(idx[0], idx[k]);
          std::swap(d2[0], d2[k]);
          break;
        }
    }
  });
}

Neighbourhoods KdTree::knn_all(int k) const {
  const Points& P = impl_->P;
  return gather_all(P.rows(), [&](Eigen::Index i, std::vector<int>& idx, std::vector<double>& d2) {
    knn(P.row(i).transpose(), k + 1, idx, d2);
    bool removed = false;
    for (std::size_t j = 0; j < idx.size(); ++j)
      if (idx[j] == static_cast<int>(i)) {
        idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(j));
        d2.erase(d2.begin() + static_cast<std::ptrdiff_t>(j));
        removed = true;
        break;
      }
    if (!removed && !idx.empty()) {  // k+1 duplicates at distance 0 hid i: drop the farthest
      idx.pop_back();
      d2.pop_back();
    }
  });
}

}  // namespace rfeps
