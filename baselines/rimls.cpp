#include "baselines/rimls.h"

#include "core/errors.h"
#include "core/knn.h"
#include "core/spacing.h"
#include "core/stopwatch.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace rfeps::baselines {

namespace {
void require_positive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v))
    throw InvalidInputError(std::string("rimls.") + name + ": must be finite and > 0, got " +
                            std::to_string(v));
}
}  // namespace

void RimlsParams::validate() const {
  normals.validate();
  require_positive(h, "h");
  require_positive(sigma_n, "sigma_n");
  if (!(sigma_r >= 0) || !std::isfinite(sigma_r))
    throw InvalidInputError("rimls.sigma_r: must be finite and >= 0 (0 = off), got " +
                            std::to_string(sigma_r));
  if (max_refit < 1)
    throw InvalidInputError("rimls.max_refit: must be >= 1, got " + std::to_string(max_refit));
  if (!(refit_tolerance >= 0) || !std::isfinite(refit_tolerance))
    throw InvalidInputError("rimls.refit_tolerance: must be finite and >= 0, got " +
                            std::to_string(refit_tolerance));
  if (max_projection_iterations < 1)
    throw InvalidInputError("rimls.max_projection_iterations: must be >= 1, got " +
                            std::to_string(max_projection_iterations));
  require_positive(projection_accuracy, "projection_accuracy");
}

void RimlsMeshParams::validate() const {
  rimls.validate();
  if (!(cell > 0) || !std::isfinite(cell))
    throw InvalidInputError("rimls.cell: must be finite and > 0, got " + std::to_string(cell));
  if (margin < 2 || margin > 1000)
    throw InvalidInputError("rimls.margin: must be in [2, 1000], got " + std::to_string(margin));
  if (!(min_component_fraction >= 0 && min_component_fraction <= 1))
    throw InvalidInputError("rimls.min_component_fraction: must be in [0, 1], got " +
                            std::to_string(min_component_fraction));
}

struct RimlsFunction::Impl {
  Impl(const Points& P_, const Points& N_, const RimlsParams& p) : tree(P_), N(N_), params(p) {}
  KdTree tree;
  Points N;
  RimlsParams params;
};

RimlsFunction::RimlsFunction(const Points& P, const Points& N, double h, const RimlsParams& params)
    : h_(h) {
  if (P.rows() == 0) throw InvalidInputError("RIMLS: empty point set");
  if (N.rows() != P.rows())
    throw InvalidInputError("RIMLS: " + std::to_string(N.rows()) + " normals for " +
                            std::to_string(P.rows()) + " points");
  if (!(h > 0) || !std::isfinite(h))
    throw InvalidInputError("RIMLS: support radius must be finite and > 0, got " +
                            std::to_string(h));
  impl_ = std::make_unique<Impl>(P, N, params);
}

RimlsFunction::~RimlsFunction() = default;

bool RimlsFunction::eval(const Eigen::Vector3d& x, double& f_out, Eigen::Vector3d& grad_out) const {
  thread_local std::vector<int> idx;
  thread_local std::vector<double> d2;
  const Points& P = impl_->tree.points();
  const Points& N = impl_->N;
  const RimlsParams& prm = impl_->params;
  const int m = impl_->tree.radius(x, h_, idx, d2);
  if (m == 0) return false;
  const double inv_h2 = 1.0 / (h_ * h_);
  const double inv_sn2 = 1.0 / (prm.sigma_n * prm.sigma_n);
  const double inv_sr2 = prm.sigma_r > 0 ? 1.0 / (prm.sigma_r * h_ * prm.sigma_r * h_) : 0.0;

  double f = 0;
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  bool have = false;
  for (int it = 0; it < prm.max_refit; ++it) {
    double sw = 0, sf = 0;
    Eigen::Vector3d sgw = Eigen::Vector3d::Zero(), sgf = Eigen::Vector3d::Zero(),
                    sn = Eigen::Vector3d::Zero();
    for (int a = 0; a < m; ++a) {
      const int j = idx[a];
      const Eigen::Vector3d px = x - P.row(j).transpose();
      const Eigen::Vector3d nj = N.row(j).transpose();
      const double fx = px.dot(nj);
      double alpha = 1;
      if (it > 0) {
        // Robust weights of Listing 1: residual term (optional) and normal term.
        if (inv_sr2 > 0) alpha *= std::exp(-(fx - f) * (fx - f) * inv_sr2);
        alpha *= std::exp(-(nj - grad).squaredNorm() * inv_sn2);
      }
      const double u = 1.0 - d2[a] * inv_h2;
      if (u <= 0) continue;
      const double u3 = u * u * u;
      const double w = alpha * u3 * u;                  // phi = (1 - d^2/h^2)^4
      const Eigen::Vector3d gw = alpha * (-8.0 * inv_h2 * u3) * px;  // d phi / dx
      sw += w;
      sgw += gw;
      sf += w * fx;
      sgf += gw * fx;
      sn += w * nj;
    }
    if (!(sw > 0)) break;
    const Eigen::Vector3d prev = grad;
    f = sf / sw;
    grad = (sgf - f * sgw + sn) / sw;
    have = true;
    if (it > 0 && (grad - prev).norm() < prm.refit_tolerance) break;
  }
  if (!have || !std::isfinite(f) || !grad.allFinite()) return false;
  f_out = f;
  grad_out = grad;
  return true;
}

bool RimlsFunction::project(Eigen::Vector3d& x, Eigen::Vector3d& normal, int& iterations) const {
  const RimlsParams& prm = impl_->params;
  iterations = 0;
  for (int it = 0; it < prm.max_projection_iterations; ++it) {
    double f;
    Eigen::Vector3d g;
    if (!eval(x, f, g)) return false;
    const double g2 = g.squaredNorm();
    if (!(g2 > 1e-20)) return false;
    const Eigen::Vector3d step = (f / g2) * g;
    x -= step;
    normal = g / std::sqrt(g2);
    ++iterations;
    if (step.norm() < prm.projection_accuracy * h_) break;
  }
  // Normal at the final position.
  double f;
  Eigen::Vector3d g;
  if (eval(x, f, g) && g.squaredNorm() > 1e-20) normal = g.normalized();
  return true;
}

double RimlsFunction::far_value(const Eigen::Vector3d& x, double& nearest_distance) const {
  thread_local std::vector<int> idx;
  thread_local std::vector<double> d2;
  impl_->tree.knn(x, 1, idx, d2);
  nearest_distance = std::sqrt(d2[0]);
  return (x - impl_->tree.points().row(idx[0]).transpose()).dot(impl_->N.row(idx[0]).transpose());
}

namespace {

std::size_t min_points(const RimlsParams& p) {
  return static_cast<std::size_t>(std::max(p.normals.k, p.normals.orient_k) + 1);
}

}  // namespace

RimlsConsolidationResult rimls_consolidate(const PointCloud& in, const RimlsParams& params) {
  params.validate();
  in.validate("rimls input");
  if (static_cast<std::size_t>(in.size()) < min_points(params))
    throw InvalidInputError("rimls input: needs at least " + std::to_string(min_points(params)) +
                            " points, got " + std::to_string(in.size()));
  if (params.use_input_normals && !in.has_normals())
    throw InvalidInputError("rimls input: use_input_normals is set but the cloud has no normals");

  RimlsConsolidationResult out;
  Stopwatch sw;
  out.delta = average_spacing(in.P);
  const Points N = params.use_input_normals
                       ? in.N
                       : estimate_oriented_normals(in.P, params.normals, "rimls input").N;
  const RimlsFunction fn(in.P, N, params.h * out.delta, params);

  const Eigen::Index n = in.size();
  out.cloud.P = in.P;
  out.cloud.N = N;
  std::vector<unsigned char> ok(static_cast<std::size_t>(n), 1);
#pragma omp parallel for schedule(dynamic, 256)
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d x = in.P.row(i).transpose();
    Eigen::Vector3d nrm = N.row(i).transpose();
    int iters = 0;
    if (fn.project(x, nrm, iters) && x.allFinite()) {
      out.cloud.P.row(i) = x.transpose();
      out.cloud.N.row(i) = nrm.transpose();
    } else {
      ok[static_cast<std::size_t>(i)] = 0;
    }
  }
  out.failed = static_cast<std::size_t>(std::count(ok.begin(), ok.end(), 0));
  out.seconds = sw.seconds();
  return out;
}

namespace {

// Marching tetrahedra on a regular grid of scalar values (f > 0 outside).
class TetMesher {
 public:
  TetMesher(const std::vector<double>& values, const Eigen::Vector3i& dims,
            const Eigen::Vector3d& origin, double cell)
      : val_(values), dims_(dims), origin_(origin), cell_(cell) {}

  TriangleMesh run() {
    // Kuhn (Freudenthal) subdivision: one tetrahedron per permutation of the axes, walking from
    // corner (0,0,0) to (1,1,1); the subdivision of shared faces agrees between cells.
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k + 1 < dims_[2]; ++k)
      for (int j = 0; j + 1 < dims_[1]; ++j)
        for (int i = 0; i + 1 < dims_[0]; ++i) {
          // Skip cells without a sign change (almost all of them).
          bool pos = false, neg = false;
          for (int c = 0; c < 8; ++c) {
            const bool in = inside(id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)));
            (in ? neg : pos) = true;
          }
          if (!(pos && neg)) continue;
          for (const auto& p : perms) {
            std::array<int, 3> g{i, j, k};
            std::array<long, 4> t;
            t[0] = id(g[0], g[1], g[2]);
            for (int s = 0; s < 3; ++s) {
              ++g[p[s]];
              t[s + 1] = id(g[0], g[1], g[2]);
            }
            tetra(t);
          }
        }
    TriangleMesh m;
    m.V.resize(static_cast<Eigen::Index>(verts_.size()), 3);
    for (std::size_t v = 0; v < verts_.size(); ++v) m.V.row(static_cast<Eigen::Index>(v)) = verts_[v].transpose();
    m.F.resize(static_cast<Eigen::Index>(faces_.size()), 3);
    for (std::size_t f = 0; f < faces_.size(); ++f)
      m.F.row(static_cast<Eigen::Index>(f)) << faces_[f][0], faces_[f][1], faces_[f][2];
    return m;
  }

 private:
  long id(int i, int j, int k) const {
    return (static_cast<long>(k) * dims_[1] + j) * dims_[0] + i;
  }
  bool inside(long v) const { return val_[static_cast<std::size_t>(v)] < 0; }  // f = 0 counts as outside
  Eigen::Vector3d pos(long v) const {
    const long i = v % dims_[0], j = (v / dims_[0]) % dims_[1], k = v / (static_cast<long>(dims_[0]) * dims_[1]);
    return origin_ + cell_ * Eigen::Vector3d(double(i), double(j), double(k));
  }
  // The vertex on edge (a inside, b outside), shared by every tetrahedron around the edge.
  int edge_vertex(long a, long b) {
    const long lo = std::min(a, b), hi = std::max(a, b);
    const unsigned long long key = static_cast<unsigned long long>(lo) * static_cast<unsigned long long>(nv()) +
                                   static_cast<unsigned long long>(hi);
    auto it = edge_map_.find(key);
    if (it != edge_map_.end()) return it->second;
    const double fa = val_[static_cast<std::size_t>(a)], fb = val_[static_cast<std::size_t>(b)];
    // Linear interpolation; clamped away from the grid vertices so that no triangle collapses.
    const double t = std::clamp(fa / (fa - fb), 1e-4, 1.0 - 1e-4);
    verts_.push_back((1 - t) * pos(a) + t * pos(b));
    const int v = static_cast<int>(verts_.size() - 1);
    edge_map_.emplace(key, v);
    return v;
  }
  long nv() const { return static_cast<long>(dims_[0]) * dims_[1] * dims_[2]; }
  // A triangle oriented so that its normal points from the inside to the outside vertices.
  void emit(int a, int b, int c, const Eigen::Vector3d& out_dir) {
    const Eigen::Vector3d n = (verts_[b] - verts_[a]).cross(verts_[c] - verts_[a]);
    if (n.dot(out_dir) >= 0) faces_.push_back({a, b, c});
    else faces_.push_back({a, c, b});
  }
  void tetra(const std::array<long, 4>& t) {
    std::array<long, 4> in, out;
    int ni = 0, no = 0;
    for (long v : t) (inside(v) ? in[ni++] : out[no++]) = v;
    if (ni == 0 || no == 0) return;
    Eigen::Vector3d ci = Eigen::Vector3d::Zero(), co = Eigen::Vector3d::Zero();
    for (int a = 0; a < ni; ++a) ci += pos(in[a]);
    for (int a = 0; a < no; ++a) co += pos(out[a]);
    const Eigen::Vector3d dir = co / no - ci / ni;
    if (ni == 1 || no == 1) {
      // One vertex separated from three: one triangle.
      const long apex = ni == 1 ? in[0] : out[0];
      const auto& others = ni == 1 ? out : in;
      int v[3];
      for (int a = 0; a < 3; ++a) v[a] = edge_vertex(apex, others[a]);
      emit(v[0], v[1], v[2], dir);
    } else {
      // Two and two: the crossing edges a-c, a-d, b-d, b-c form a quad.
      const int v0 = edge_vertex(in[0], out[0]), v1 = edge_vertex(in[0], out[1]);
      const int v2 = edge_vertex(in[1], out[1]), v3 = edge_vertex(in[1], out[0]);
      emit(v0, v1, v2, dir);
      emit(v0, v2, v3, dir);
    }
  }

  const std::vector<double>& val_;
  Eigen::Vector3i dims_;
  Eigen::Vector3d origin_;
  double cell_;
  std::unordered_map<unsigned long long, int> edge_map_;
  std::vector<Eigen::Vector3d> verts_;
  std::vector<std::array<int, 3>> faces_;
};

// Drops the connected components (through shared vertices) with fewer faces than `fraction` x
// the largest one, and the vertices they leave unused. Returns the number of dropped components.
std::size_t drop_small_components(TriangleMesh& m, double fraction) {
  const Eigen::Index nv = m.V.rows(), nf = m.F.rows();
  if (nf == 0 || fraction <= 0) return 0;
  std::vector<int> parent(static_cast<std::size_t>(nv));
  for (Eigen::Index v = 0; v < nv; ++v) parent[static_cast<std::size_t>(v)] = static_cast<int>(v);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 2; ++c) {
      const int a = find(m.F(f, c)), b = find(m.F(f, c + 1));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::unordered_map<int, std::size_t> faces_of;
  for (Eigen::Index f = 0; f < nf; ++f) ++faces_of[find(m.F(f, 0))];
  std::size_t largest = 0;
  for (const auto& [root, count] : faces_of) largest = std::max(largest, count);
  const double keep_at = fraction * double(largest);
  std::size_t dropped = 0;
  for (const auto& [root, count] : faces_of) dropped += double(count) < keep_at;
  if (dropped == 0) return 0;
  std::vector<int> remap(static_cast<std::size_t>(nv), -1);
  std::vector<Eigen::Index> kept_faces;
  for (Eigen::Index f = 0; f < nf; ++f)
    if (double(faces_of[find(m.F(f, 0))]) >= keep_at) kept_faces.push_back(f);
  TriangleMesh out;
  int next = 0;
  out.F.resize(static_cast<Eigen::Index>(kept_faces.size()), 3);
  for (std::size_t r = 0; r < kept_faces.size(); ++r)
    for (int c = 0; c < 3; ++c) {
      int& t = remap[static_cast<std::size_t>(m.F(kept_faces[r], c))];
      if (t < 0) t = next++;
      out.F(static_cast<Eigen::Index>(r), c) = t;
    }
  out.V.resize(next, 3);
  for (Eigen::Index v = 0; v < nv; ++v)
    if (remap[static_cast<std::size_t>(v)] >= 0) out.V.row(remap[static_cast<std::size_t>(v)]) = m.V.row(v);
  m = std::move(out);
  return dropped;
}

}  // namespace

RimlsMeshResult rimls_reconstruct(const PointCloud& in, const RimlsMeshParams& params) {
  params.validate();
  in.validate("rimls input");
  if (!in.has_normals())
    throw InvalidInputError("rimls input: reconstruction needs an oriented point cloud (normals)");
  if (in.size() < 7)
    throw InvalidInputError("rimls input: needs at least 7 points, got " + std::to_string(in.size()));

  RimlsMeshResult out;
  Stopwatch sw;
  out.delta = average_spacing(in.P);
  const double h = params.rimls.h * out.delta;
  const RimlsFunction fn(in.P, in.N, h, params.rimls);

  const double cell = params.cell * out.delta;
  const Eigen::Vector3d lo = in.P.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = in.P.colwise().maxCoeff().transpose();
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant(params.margin * cell);
  Eigen::Vector3i dims;
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi[a] - lo[a]) / cell) + 2.0 * params.margin;
    dims[a] = static_cast<int>(cells) + 1;
    total *= dims[a];
  }
  if (total > double(1 << 27))
    throw InvalidInputError("rimls: grid of " + std::to_string(dims[0]) + " x " +
                            std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                            " vertices is too large; raise rimls.cell");
  out.grid = dims;

  const long nx = dims[0], ny = dims[1], nz = dims[2];
  std::vector<double> val(static_cast<std::size_t>(nx * ny * nz));
  std::vector<unsigned char> used_rimls(val.size(), 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        const std::size_t v = static_cast<std::size_t>((k * ny + j) * nx + i);
        const bool boundary = i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1;
        const Eigen::Vector3d x = origin + cell * Eigen::Vector3d(double(i), double(j), double(k));
        double dist;
        double f = fn.far_value(x, dist);
        if (!boundary && dist < h) {
          double fr;
          Eigen::Vector3d g;
          if (fn.eval(x, fr, g)) {
            f = fr;
            used_rimls[v] = 1;
          }
        }
        // The grid boundary is outside by construction, which closes the extracted surface.
        if (boundary) f = std::max(std::abs(f), cell);
        val[v] = f;
      }
  out.rimls_evaluations = static_cast<std::size_t>(std::count(used_rimls.begin(), used_rimls.end(), 1));
  out.mesh = TetMesher(val, dims, origin, cell).run();
  out.dropped_components = drop_small_components(out.mesh, params.min_component_fraction);
  out.seconds = sw.seconds();
  return out;
}

}  // namespace rfeps::baselines
