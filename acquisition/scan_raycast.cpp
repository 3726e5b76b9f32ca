// First hits of arbitrary rays on a mesh with Embree (the only file of the acquisition module that
// includes it).
#include "acquisition/acquisition.h"

#include "core/errors.h"

#include <embree3/rtcore.h>

#include <limits>
#include <memory>
#include <stdexcept>

namespace rfeps::acquisition {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Eigen::RowVector3d o0 = Eigen::RowVector3d::Zero();
  bool empty = true;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.F.rows() == 0) return;
  impl_->empty = false;
  impl_->device = rtcNewDevice("threads=1");
  if (!impl_->device) throw std::runtime_error("acquisition: Embree rtcNewDevice failed");
  impl_->scene = rtcNewScene(impl_->device);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), static_cast<std::size_t>(mesh.V.rows())));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), static_cast<std::size_t>(mesh.F.rows())));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("acquisition: Embree buffer allocation failed");
  }
  // Coordinates relative to the mesh's first vertex keep float's precision for parts far from
  // the origin; the hit points are recomputed in double from (face, u, v) by the caller.
  impl_->o0 = mesh.V.row(0);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.V(i, k) - impl_->o0(k));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(mesh.F(f, k));
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
}

RayCaster::~RayCaster() = default;

RayHits RayCaster::first_hits(const Points& origins, const Points& directions) const {
  if (origins.rows() != directions.rows()) throw InvalidInputError("first_hits: origins and directions differ in count");
  const std::size_t n = static_cast<std::size_t>(origins.rows());
  RayHits h;
  h.face.assign(n, -1);
  h.u.assign(n, 0.0);
  h.v.assign(n, 0.0);
  h.t.assign(n, std::numeric_limits<double>::infinity());
  if (impl_->empty || n == 0) return h;
  const Eigen::RowVector3d o0 = impl_->o0;
  RTCScene scene = impl_->scene;
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(dynamic, 1024)
  for (long long i = 0; i < count; ++i) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(origins(i, 0) - o0(0));
    rh.ray.org_y = static_cast<float>(origins(i, 1) - o0(1));
    rh.ray.org_z = static_cast<float>(origins(i, 2) - o0(2));
    rh.ray.dir_x = static_cast<float>(directions(i, 0));
    rh.ray.dir_y = static_cast<float>(directions(i, 1));
    rh.ray.dir_z = static_cast<float>(directions(i, 2));
    rh.ray.tnear = 0.f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    const std::size_t k = static_cast<std::size_t>(i);
    h.face[k] = static_cast<int>(rh.hit.primID);
    h.u[k] = rh.hit.u;
    h.v[k] = rh.hit.v;
    h.t[k] = rh.ray.tfar;
  }
  return h;
}

}  // namespace rfeps::acquisition
