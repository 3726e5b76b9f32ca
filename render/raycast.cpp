#include "render/raycast.h"

#include "core/errors.h"

#include <embree3/rtcore.h>

#include <limits>
#include <memory>
#include <stdexcept>

namespace rfeps::render {

Hits cast_rays(const TriangleMesh& mesh, const Camera& camera) {
  const std::size_t n = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  Hits h;
  h.face.assign(n, -1);
  h.u.assign(n, 0.f);
  h.v.assign(n, 0.f);
  h.depth.assign(n, std::numeric_limits<float>::infinity());
  if (mesh.F.rows() == 0) return h;
  RTCDevice device = rtcNewDevice("threads=1");
  if (!device) throw std::runtime_error("rfeps render: Embree rtcNewDevice failed");
  std::unique_ptr<RTCDeviceTy, decltype(&rtcReleaseDevice)> dev(device, &rtcReleaseDevice);
  RTCScene scene = rtcNewScene(device);
  std::unique_ptr<RTCSceneTy, decltype(&rtcReleaseScene)> sc(scene, &rtcReleaseScene);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), static_cast<std::size_t>(mesh.V.rows())));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), static_cast<std::size_t>(mesh.F.rows())));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("rfeps render: Embree buffer allocation failed");
  }
  // Vertices relative to the camera centre, so that float keeps the precision of small features
  // far from the origin.
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.V(i, k) - camera.center(k));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(mesh.F(f, k));
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  const Eigen::Vector3d dir = -camera.toward_eye;
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < camera.height; ++y) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d o = camera.pixel_origin(x + 0.5, y + 0.5) - camera.center;
      RTCRayHit rh{};
      rh.ray.org_x = static_cast<float>(o.x());
      rh.ray.org_y = static_cast<float>(o.y());
      rh.ray.org_z = static_cast<float>(o.z());
      rh.ray.dir_x = static_cast<float>(dir.x());
      rh.ray.dir_y = static_cast<float>(dir.y());
      rh.ray.dir_z = static_cast<float>(dir.z());
      rh.ray.tnear = 0.f;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(camera.width) + static_cast<std::size_t>(x);
      h.face[i] = static_cast<int>(rh.hit.primID);
      h.u[i] = rh.hit.u;
      h.v[i] = rh.hit.v;
      h.depth[i] = rh.ray.tfar;
    }
  }
  return h;
}

}  // namespace rfeps::render
