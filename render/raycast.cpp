#include "render/raycast.h"

#include "core/errors.h"

#include <embree3/rtcore.h>

#include <limits>
#include <memory>
#include <stdexcept>

namespace rfeps::render {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(const TriangleMesh& mesh, const Eigen::Vector3d& relative_to) : impl_(std::make_unique<Impl>()) {
  impl_->origin = relative_to;
  if (mesh.F.rows() == 0) return;
  impl_->device = rtcNewDevice("threads=1");
  if (!impl_->device) throw std::runtime_error("Embree rtcNewDevice failed");
  impl_->scene = rtcNewScene(impl_->device);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), static_cast<std::size_t>(mesh.V.rows())));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), static_cast<std::size_t>(mesh.F.rows())));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("Embree buffer allocation failed");
  }
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.V(i, k) - relative_to(k));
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
  if (!impl_->scene || n == 0) return h;
  const Eigen::Vector3d o0 = impl_->origin;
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

Hits cast_rays(const TriangleMesh& mesh, const Camera& camera) {
  const std::size_t n = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  Hits h;
  h.face.assign(n, -1);
  h.u.assign(n, 0.f);
  h.v.assign(n, 0.f);
  h.depth.assign(n, std::numeric_limits<float>::infinity());
  if (mesh.F.rows() == 0) return h;
  // One ray per pixel centre, along the view direction; vertices relative to the camera centre.
  Points O(static_cast<Eigen::Index>(n), 3), D(static_cast<Eigen::Index>(n), 3);
  const Eigen::RowVector3d dir = (-camera.toward_eye).transpose();
#pragma omp parallel for schedule(static)
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Index i = static_cast<Eigen::Index>(y) * camera.width + x;
      O.row(i) = camera.pixel_origin(x + 0.5, y + 0.5).transpose();
      D.row(i) = dir;
    }
  const RayHits r = RayCaster(mesh, camera.center).first_hits(O, D);
  for (std::size_t i = 0; i < n; ++i) {
    if (r.face[i] < 0) continue;
    h.face[i] = r.face[i];
    h.u[i] = static_cast<float>(r.u[i]);
    h.v[i] = static_cast<float>(r.v[i]);
    h.depth[i] = static_cast<float>(r.t[i]);
  }
  return h;
}

}  // namespace rfeps::render
