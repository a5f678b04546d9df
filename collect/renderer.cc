#include "collect/renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"

namespace dcuprl {
namespace {

// log2 to ~0.01 (mip selection needs no more): exponent bits plus a quadratic on the mantissa.
inline float fast_log2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 0xff) - 127);
  bits = (bits & 0x007fffffu) | 0x3f800000u;  // mantissa in [1, 2)
  float m;
  std::memcpy(&m, &bits, sizeof(m));
  return exponent + (-0.34484843f * m + 2.02466578f) * m - 0.67487759f;
}

// What shading needs per triangle, flattened so the hot loop touches one array.
struct TriangleShading {
  Eigen::Vector2f uv0, uv1, uv2;
  Eigen::Vector3f normal;       // unit, from the winding
  float log2_texels_per_m = 0;  // texture density, for mip level selection
};

struct MeshShading {
  int texture = -1;
  Eigen::Vector3f color;
  bool obstacle = false;
  std::vector<TriangleShading> triangles;
};

}  // namespace

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<MeshShading> meshes;
  const std::vector<Texture>* textures = nullptr;
  RenderSpec spec;
  Eigen::Vector3f light;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void shade(int mesh, unsigned prim, float bu, float bv, const Eigen::Vector3f& dir, float t, float pixel_angle,
             float out[3]) const {
    const MeshShading& m = meshes[static_cast<size_t>(mesh)];
    const TriangleShading& tri = m.triangles[prim];
    float albedo[3] = {m.color.x(), m.color.y(), m.color.z()};
    const float dir_norm = dir.norm();
    Eigen::Vector3f n = tri.normal;
    float cos_view = n.dot(dir) / dir_norm;
    if (cos_view > 0) {  // seen from behind: light the face the camera sees
      n = -n;
    } else {
      cos_view = -cos_view;
    }
    if (m.texture >= 0) {
      const float w0 = 1.0f - bu - bv;
      const Eigen::Vector2f uv = w0 * tri.uv0 + bu * tri.uv1 + bv * tri.uv2;
      // Footprint of the pixel on the surface, in texels: distance x pixel angle, stretched at grazing view.
      const float footprint_m = t * dir_norm * pixel_angle / std::max(std::sqrt(cos_view), 0.3f);
      const float lod = fast_log2(std::max(footprint_m, 1e-6f)) + tri.log2_texels_per_m;
      float tex[3];
      (*textures)[static_cast<size_t>(m.texture)].sample(uv.x(), uv.y(), lod, tex);
      for (int c = 0; c < 3; ++c) albedo[c] *= tex[c];
    }
    const float lambert = std::max(0.0f, n.dot(light));
    const float k = static_cast<float>(spec.ambient) + (1.0f - static_cast<float>(spec.ambient)) * lambert;
    for (int c = 0; c < 3; ++c) out[c] = albedo[c] * k;
  }

  void sky(const Eigen::Vector3f& dir, float out[3]) const {
    const float up = std::clamp(dir.z() / dir.norm(), 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c) {
      out[c] = static_cast<float>(spec.sky_horizon[c] + up * (spec.sky_zenith[c] - spec.sky_horizon[c]));
    }
  }
};

Renderer::Renderer(const std::vector<TriangleMesh>& meshes, const std::vector<Texture>& textures,
                   const RenderSpec& spec)
    : impl_(std::make_unique<Impl>()) {
  impl_->textures = &textures;
  impl_->spec = spec;
  impl_->light = spec.light_dir.normalized().cast<float>();
  // One build thread: the BVH is small, and the process thread budget is spent by our own workers.
  impl_->device = rtcNewDevice("threads=1,set_affinity=0");
  if (!impl_->device) throw RunError("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (size_t mi = 0; mi < meshes.size(); ++mi) {
    const TriangleMesh& m = meshes[mi];
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.positions.size()));
    for (size_t i = 0; i < m.positions.size(); ++i) {
      vb[3 * i] = m.positions[i].x();
      vb[3 * i + 1] = m.positions[i].y();
      vb[3 * i + 2] = m.positions[i].z();
    }
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.triangles.size()));
    MeshShading shading;
    shading.texture = m.texture;
    shading.color = m.color;
    shading.obstacle = m.obstacle;
    const Texture* tex = m.texture >= 0 ? &textures.at(static_cast<size_t>(m.texture)) : nullptr;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      for (int k = 0; k < 3; ++k) ib[3 * t + k] = tri[k];
      const Eigen::Vector3f& a = m.positions[tri[0]];
      const Eigen::Vector3f& b = m.positions[tri[1]];
      const Eigen::Vector3f& c = m.positions[tri[2]];
      TriangleShading ts;
      Eigen::Vector3f cross = (b - a).cross(c - a);
      ts.normal = cross.norm() > 0 ? cross.normalized() : Eigen::Vector3f::UnitZ();
      if (!m.uvs.empty()) {
        ts.uv0 = m.uvs[tri[0]];
        ts.uv1 = m.uvs[tri[1]];
        ts.uv2 = m.uvs[tri[2]];
      } else {
        ts.uv0 = ts.uv1 = ts.uv2 = Eigen::Vector2f::Zero();
      }
      if (tex) {
        const Eigen::Vector2f du = ts.uv1 - ts.uv0, dv = ts.uv2 - ts.uv0;
        const float uv_area = std::abs(du.x() * dv.y() - du.y() * dv.x()) * tex->width() * tex->height();
        const float area = cross.norm();
        ts.log2_texels_per_m = area > 0 && uv_area > 0 ? 0.5f * std::log2(uv_area / area) : 0.0f;
      }
      shading.triangles.push_back(ts);
    }
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    if (id != mi) throw RunError("Embree: unexpected geometry id");
    impl_->meshes.push_back(std::move(shading));
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE) throw RunError("Embree: scene build failed");
}

Renderer::~Renderer() = default;

void Renderer::render(const PinholeCamera& cam, const Eigen::Isometry3d& world_from_camera, uint8_t* rgb,
                      float* depth) const {
  const Eigen::Matrix3f R = world_from_camera.linear().cast<float>();
  const Eigen::Vector3f o = world_from_camera.translation().cast<float>();
  const float far = static_cast<float>(cam.far_m);
  const float pixel_angle = static_cast<float>(1.0 / cam.fx);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRayHit8 packet;   // RTC_ALIGN(32) in the header
  alignas(32) int valid[8];  // rtcIntersect8 requires the mask 32-byte aligned too
  Eigen::Vector3f dirs[8];
  // Optical-frame rays of one row differ only in x: rotate the row's first ray and step along R's x column.
  const Eigen::Vector3f step_x = R.col(0) * static_cast<float>(1.0 / cam.fx);
  for (int row = 0; row < cam.height; ++row) {
    const Eigen::Vector3f row_start = R * cam.ray(row, 0).cast<float>();
    for (int col0 = 0; col0 < cam.width; col0 += 8) {
      for (int k = 0; k < 8; ++k) {
        const int col = col0 + k;
        valid[k] = col < cam.width ? -1 : 0;
        dirs[k] = row_start + static_cast<float>(std::min(col, cam.width - 1)) * step_x;
        packet.ray.org_x[k] = o.x();
        packet.ray.org_y[k] = o.y();
        packet.ray.org_z[k] = o.z();
        packet.ray.dir_x[k] = dirs[k].x();
        packet.ray.dir_y[k] = dirs[k].y();
        packet.ray.dir_z[k] = dirs[k].z();
        packet.ray.tnear[k] = 0.0f;
        packet.ray.tfar[k] = far;  // the optical-frame direction has z = 1: t is the z-depth
        packet.ray.time[k] = 0.0f;
        packet.ray.mask[k] = 0xFFFFFFFFu;
        packet.ray.id[k] = static_cast<unsigned>(k);
        packet.ray.flags[k] = 0;
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid, impl_->scene, &context, &packet);
      for (int k = 0; k < 8 && col0 + k < cam.width; ++k) {
        const size_t pixel = static_cast<size_t>(row) * cam.width + col0 + k;
        float color[3];
        if (packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
          depth[pixel] = far;
          impl_->sky(dirs[k], color);
        } else {
          depth[pixel] = packet.ray.tfar[k];
          impl_->shade(static_cast<int>(packet.hit.geomID[k]), packet.hit.primID[k], packet.hit.u[k], packet.hit.v[k],
                       dirs[k], packet.ray.tfar[k], pixel_angle, color);
        }
        for (int c = 0; c < 3; ++c) {
          rgb[pixel * 3 + c] = static_cast<uint8_t>(std::clamp(color[c], 0.0f, 1.0f) * 255.0f + 0.5f);
        }
      }
    }
  }
}

RayHit Renderer::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {t_max, -1};
  return {rh.ray.tfar, static_cast<int>(rh.hit.geomID)};
}

int Renderer::count_obstacle_crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d d = direction.normalized();
  Eigen::Vector3d o = origin;
  int crossings = 0;
  for (int guard = 0; guard < 10000; ++guard) {
    RayHit hit = cast(o, d, 1e6);
    if (hit.mesh < 0) break;
    if (impl_->meshes[static_cast<size_t>(hit.mesh)].obstacle) ++crossings;
    o += d * (hit.t + 1e-4);
  }
  return crossings;
}

}  // namespace dcuprl
