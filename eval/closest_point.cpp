#include "eval/closest_point.h"

#include "core/errors.h"

#include <Eigen/Geometry>

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rfeps::eval {

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b, double& t) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  t = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

namespace {

// Closest point on the three edges of a (nearly) degenerate triangle.
Eigen::Vector3d closest_on_edges(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                 Eigen::Vector3d& bary) {
  double t;
  Eigen::Vector3d best = closest_point_on_segment(q, a, b, t);
  double best_d2 = (q - best).squaredNorm();
  bary = Eigen::Vector3d(1 - t, t, 0);
  Eigen::Vector3d p = closest_point_on_segment(q, b, c, t);
  double d2 = (q - p).squaredNorm();
  if (d2 < best_d2) {
    best = p;
    best_d2 = d2;
    bary = Eigen::Vector3d(0, 1 - t, t);
  }
  p = closest_point_on_segment(q, c, a, t);
  d2 = (q - p).squaredNorm();
  if (d2 < best_d2) {
    best = p;
    bary = Eigen::Vector3d(t, 0, 1 - t);
  }
  return best;
}

}  // namespace

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& bary) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  // A triangle whose normal vanishes relative to its edges has no stable interior region:
  // its closest point lies on one of its edges.
  const double n2 = ab.cross(ac).squaredNorm();
  const double l2 = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  if (!(n2 > 1e-24 * l2 * l2)) return closest_on_edges(q, a, b, c, bary);

  // Voronoi regions of the vertices, edges and face (Ericson 2005, Sec. 5.1.5).
  const Eigen::Vector3d ap = q - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = Eigen::Vector3d(1, 0, 0);
    return a;
  }
  const Eigen::Vector3d bp = q - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = Eigen::Vector3d(0, 1, 0);
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    bary = Eigen::Vector3d(1 - v, v, 0);
    return a + v * ab;
  }
  const Eigen::Vector3d cp = q - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = Eigen::Vector3d(0, 0, 1);
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    bary = Eigen::Vector3d(1 - w, 0, w);
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = Eigen::Vector3d(0, 1 - w, w);
    return b + w * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  bary = Eigen::Vector3d(1 - v - w, v, w);
  return a + ab * v + ac * w;
}

namespace {

// The mesh in double precision, read by the Embree callback.
struct MeshData {
  TriangleMesh mesh;
  Points normals;
  std::vector<char> degenerate;
  double max_abs_coord = 0;

  Eigen::Vector3d vertex(int f, int c) const { return mesh.V.row(mesh.F(f, c)).transpose(); }
};

}  // namespace

struct ClosestPointIndex::Impl {
  MeshData data;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

struct QueryState {
  const MeshData* impl;
  Eigen::Vector3d q;
  const Eigen::Vector3d* normal = nullptr;  // reference normal for ties, or null
  double slack;     // absolute float-rounding allowance added to the query radius
  double tie_abs;   // absolute tolerance of a tie in squared distance
  double min_d2 = std::numeric_limits<double>::infinity();  // exact minimum so far
  // The chosen face (the minimum's face, or a better-aligned face tied with it).
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_align = -1;
  int best_face = -1;
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d best_bary = Eigen::Vector3d::Zero();

  double tie_band() const { return min_d2 + 1e-9 * min_d2 + tie_abs; }
};

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<QueryState*>(args->userPtr);
  const auto* impl = s->impl;
  const int f = static_cast<int>(args->primID);
  Eigen::Vector3d bary;
  const Eigen::Vector3d p =
      closest_point_on_triangle(s->q, impl->vertex(f, 0), impl->vertex(f, 1), impl->vertex(f, 2), bary);
  const double d2 = (s->q - p).squaredNorm();
  const bool deg_f = impl->degenerate[static_cast<std::size_t>(f)] != 0;
  const double align = s->normal ? std::abs(s->normal->dot(impl->normals.row(f).transpose())) : 0.0;
  bool take = false;
  if (s->normal) {
    // Choose by alignment among the faces tied (within rounding) with the minimum.
    const bool new_min = d2 < s->min_d2;
    if (new_min) s->min_d2 = d2;
    if (d2 <= s->tie_band()) {
      if (s->best_face < 0 || s->best_d2 > s->tie_band()) take = true;  // no valid choice yet
      else if (align != s->best_align) take = align > s->best_align;
      else take = d2 != s->best_d2 ? d2 < s->best_d2 : f < s->best_face;
    }
  } else if (d2 < s->best_d2) {
    take = true;
  } else if (d2 == s->best_d2 && s->best_face >= 0) {
    // Exact ties (a shared edge or vertex): prefer a face with a normal, then the lower index,
    // so the answer does not depend on the traversal order.
    const bool deg_b = impl->degenerate[static_cast<std::size_t>(s->best_face)] != 0;
    take = deg_f != deg_b ? !deg_f : f < s->best_face;
  }
  if (!s->normal) s->min_d2 = std::min(s->min_d2, d2);
  if (take) {
    s->best_d2 = d2;
    s->best_align = align;
    s->best_face = f;
    s->best_point = p;
    s->best_bary = bary;
  }
  // Shrink the search sphere, conservatively: the BVH holds float copies of the vertices and
  // compares in float, so keep every triangle whose double distance could still be within the
  // tie band of the minimum.
  const double r = std::sqrt(s->tie_band()) * (1.0 + 1e-5) + s->slack;
  const float rf = static_cast<float>(r);
  if (rf < args->query->radius) {
    args->query->radius = std::nextafter(rf, std::numeric_limits<float>::infinity());
    return true;
  }
  return false;
}

}  // namespace

ClosestPointIndex::ClosestPointIndex(const TriangleMesh& mesh, const std::string& what)
    : impl_(std::make_unique<Impl>()) {
  if (mesh.V.rows() == 0) throw InvalidInputError(what + ": the mesh has no vertices");
  if (mesh.F.rows() == 0) throw InvalidInputError(what + ": the mesh has no faces");
  mesh.validate(what);
  Impl& e = *impl_;
  MeshData& m = e.data;
  m.mesh = mesh;
  const Eigen::Index nf = mesh.F.rows(), nv = mesh.V.rows();
  m.normals.setZero(nf, 3);
  m.degenerate.assign(static_cast<std::size_t>(nf), 0);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = m.vertex(static_cast<int>(f), 0), b = m.vertex(static_cast<int>(f), 1),
                          c = m.vertex(static_cast<int>(f), 2);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double l2 = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
    if (n.squaredNorm() > 1e-24 * l2 * l2)
      m.normals.row(f) = n.normalized().transpose();
    else
      m.degenerate[static_cast<std::size_t>(f)] = 1;
  }
  m.max_abs_coord = mesh.V.cwiseAbs().maxCoeff();
  if (!(m.max_abs_coord < 1e18)) throw InvalidInputError(what + ": vertex coordinates too large for the BVH");

  e.device = rtcNewDevice(nullptr);
  if (!e.device) throw std::runtime_error(what + ": Embree rtcNewDevice failed");
  e.scene = rtcNewScene(e.device);
  RTCGeometry geom = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), static_cast<std::size_t>(nv)));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), static_cast<std::size_t>(nf)));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error(what + ": Embree could not allocate the geometry buffers");
  }
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int c = 0; c < 3; ++c) vb[3 * i + c] = static_cast<float>(mesh.V(i, c));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) ib[3 * f + c] = static_cast<unsigned>(mesh.F(f, c));
  rtcSetGeometryPointQueryFunction(geom, closest_point_callback);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(e.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(e.scene);
  const RTCError err = rtcGetDeviceError(e.device);
  if (err != RTC_ERROR_NONE)
    throw std::runtime_error(what + ": Embree failed to build the BVH (error " + std::to_string(err) + ")");
}

ClosestPointIndex::~ClosestPointIndex() = default;
ClosestPointIndex::ClosestPointIndex(ClosestPointIndex&&) noexcept = default;
ClosestPointIndex& ClosestPointIndex::operator=(ClosestPointIndex&&) noexcept = default;

const TriangleMesh& ClosestPointIndex::mesh() const { return impl_->data.mesh; }
const Points& ClosestPointIndex::face_normals() const { return impl_->data.normals; }

ClosestPoint ClosestPointIndex::query(const Eigen::Vector3d& q, const Eigen::Vector3d* normal) const {
  if (!q.allFinite()) throw InvalidInputError("closest point query: the query point is NaN or Inf");
  QueryState s;
  s.impl = &impl_->data;
  s.q = q;
  s.normal = normal;
  const double scale = impl_->data.max_abs_coord + q.cwiseAbs().maxCoeff();
  // Float rounding of the vertices and of the query (2^-24 relative each), with margin.
  s.slack = 8.0 * 0x1.0p-24 * scale;
  s.tie_abs = normal ? (1e-15 * scale) * (1e-15 * scale) : 0.0;
  RTCPointQuery pq;
  pq.x = static_cast<float>(q.x());
  pq.y = static_cast<float>(q.y());
  pq.z = static_cast<float>(q.z());
  pq.time = 0.f;
  pq.radius = std::numeric_limits<float>::infinity();
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &pq, &ctx, nullptr, &s);
  if (s.best_face < 0) {
    // Embree culled everything (cannot happen for a finite query on a non-empty mesh); fall back.
    return closest_point_brute_force(impl_->data.mesh, q);
  }
  ClosestPoint r;
  r.distance = std::sqrt(s.min_d2);
  r.point = s.best_point;
  r.face = s.best_face;
  r.bary = s.best_bary;
  return r;
}

ClosestPoints ClosestPointIndex::query_all(const Points& Q, const Points* normals) const {
  if (!Q.allFinite()) throw InvalidInputError("closest point queries: NaN or Inf in the query points");
  if (normals && normals->rows() != Q.rows())
    throw InvalidInputError("closest point queries: " + std::to_string(normals->rows()) + " normals for " +
                            std::to_string(Q.rows()) + " query points");
  ClosestPoints out;
  const Eigen::Index n = Q.rows();
  out.distance.resize(static_cast<std::size_t>(n));
  out.point.resize(n, 3);
  out.face.resize(static_cast<std::size_t>(n));
  out.bary.resize(n, 3);
#pragma omp parallel for schedule(dynamic, 512)
  for (Eigen::Index i = 0; i < n; ++i) {
    ClosestPoint c;
    if (normals) {
      const Eigen::Vector3d n = normals->row(i).transpose();
      c = query(Q.row(i).transpose(), &n);
    } else {
      c = query(Q.row(i).transpose());
    }
    out.distance[static_cast<std::size_t>(i)] = c.distance;
    out.point.row(i) = c.point.transpose();
    out.face[static_cast<std::size_t>(i)] = c.face;
    out.bary.row(i) = c.bary.transpose();
  }
  return out;
}

std::vector<double> ClosestPointIndex::distances(const Points& Q) const {
  if (!Q.allFinite()) throw InvalidInputError("closest point queries: NaN or Inf in the query points");
  std::vector<double> d(static_cast<std::size_t>(Q.rows()));
#pragma omp parallel for schedule(dynamic, 512)
  for (Eigen::Index i = 0; i < Q.rows(); ++i) d[static_cast<std::size_t>(i)] = query(Q.row(i).transpose()).distance;
  return d;
}

ClosestPoint closest_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& q) {
  if (mesh.F.rows() == 0) throw InvalidInputError("closest_point_brute_force: the mesh has no faces");
  ClosestPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector3d bary;
    const Eigen::Vector3d p = closest_point_on_triangle(q, mesh.V.row(mesh.F(f, 0)).transpose(),
                                                        mesh.V.row(mesh.F(f, 1)).transpose(),
                                                        mesh.V.row(mesh.F(f, 2)).transpose(), bary);
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.point = p;
      best.face = static_cast<int>(f);
      best.bary = bary;
    }
  }
  best.distance = std::sqrt(best_d2);
  return best;
}

}  // namespace rfeps::eval
