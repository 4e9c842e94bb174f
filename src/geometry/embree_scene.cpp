#include "adf/geometry/embree_scene.h"

#include <embree3/rtcore.h>

#include <array>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "adf/core/error.h"

namespace adf {

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Shared with Embree: it reads vertices with 16-byte loads, so the buffer carries one float
  // of padding past the last vertex.
  std::vector<float> vertex_buffer;
  std::vector<std::uint32_t> index_buffer;
  bool stream_supported = false;

  std::mutex error_mutex;
  std::string first_error;

  static void on_error(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    const std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->first_error.empty())
      self->first_error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
  }
  void throw_if_error() {
    const std::lock_guard<std::mutex> lock(error_mutex);
    if (!first_error.empty()) throw std::runtime_error(first_error);
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  Eigen::Vector3f vertex(std::uint32_t i) const {
    return Eigen::Vector3f(vertex_buffer[3 * i], vertex_buffer[3 * i + 1], vertex_buffer[3 * i + 2]);
  }
  Eigen::Vector3f normal_of(unsigned prim) const {
    const std::uint32_t* tri = &index_buffer[3 * static_cast<std::size_t>(prim)];
    const Eigen::Vector3f v0 = vertex(tri[0]);
    const Eigen::Vector3f n = (vertex(tri[1]) - v0).cross(vertex(tri[2]) - v0);
    const float length = n.norm();
    return length > 0.0f ? Eigen::Vector3f(n / length) : Eigen::Vector3f::Zero();
  }
};

namespace {

void fill_ray(RTCRay& ray, const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
              float t_far) {
  ray.org_x = origin.x();
  ray.org_y = origin.y();
  ray.org_z = origin.z();
  ray.dir_x = direction.x();
  ray.dir_y = direction.y();
  ray.dir_z = direction.z();
  ray.tnear = t_near;
  ray.tfar = t_far;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
}

void init_rayhit(RTCRayHit& rh, const MeshRay& ray) {
  fill_ray(rh.ray, ray.origin, ray.direction, ray.t_near, ray.t_far);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

constexpr std::size_t kBatch = 64;  // rays per stream call (stack buffers)

}  // namespace

EmbreeScene::EmbreeScene(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.check_valid();
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                                          std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(m.device, &Impl::on_error, &m);
  m.stream_supported = rtcGetDeviceProperty(m.device, RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED) != 0;

  m.vertex_buffer.resize(3 * mesh.vertices.size() + 1, 0.0f);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) m.vertex_buffer[3 * i + static_cast<std::size_t>(k)] = mesh.vertices[i][k];
  m.index_buffer.resize(3 * mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      m.index_buffer[3 * i + static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(mesh.triangles[i][k]);

  m.scene = rtcNewScene(m.device);
  // Robust mode: watertight across shared edges, no leaks between adjacent triangles.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  if (!mesh.triangles.empty()) {
    RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.vertex_buffer.data(), 0,
                               3 * sizeof(float), mesh.vertices.size());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.index_buffer.data(), 0,
                               3 * sizeof(std::uint32_t), mesh.triangles.size());
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(m.scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(m.scene);
  m.throw_if_error();
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

int EmbreeScene::num_triangles() const { return static_cast<int>(impl_->index_buffer.size() / 3); }

Hit EmbreeScene::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
                           float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  init_rayhit(rh, MeshRay{origin, direction, t_near, t_far});
  rtcIntersect1(impl_->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.t = rh.ray.tfar;
  hit.prim_id = static_cast<int>(rh.hit.primID);
  hit.normal = impl_->normal_of(rh.hit.primID);
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return hit;
}

bool EmbreeScene::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
                           float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  fill_ray(ray, origin, direction, t_near, t_far);
  rtcOccluded1(impl_->scene, &context, &ray);
  // Embree marks an occluded ray by setting tfar to -inf.
  return ray.tfar < 0.0f;
}

void EmbreeScene::intersect(std::span<const MeshRay> rays, std::span<Hit> hits) const {
  ADF_CHECK(rays.size() == hits.size(), "EmbreeScene::intersect: rays and hits differ in size");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  std::array<RTCRayHit, kBatch> buffer;
  for (std::size_t begin = 0; begin < rays.size(); begin += kBatch) {
    const std::size_t count = std::min(kBatch, rays.size() - begin);
    for (std::size_t i = 0; i < count; ++i) init_rayhit(buffer[i], rays[begin + i]);
    if (impl_->stream_supported) {
      rtcIntersect1M(impl_->scene, &context, buffer.data(), static_cast<unsigned>(count), sizeof(RTCRayHit));
    } else {
      for (std::size_t i = 0; i < count; ++i) rtcIntersect1(impl_->scene, &context, &buffer[i]);
    }
    for (std::size_t i = 0; i < count; ++i) {
      const RTCRayHit& rh = buffer[i];
      Hit& hit = hits[begin + i];
      hit = Hit{};
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      hit.t = rh.ray.tfar;
      hit.prim_id = static_cast<int>(rh.hit.primID);
      hit.normal = impl_->normal_of(rh.hit.primID);
      hit.u = rh.hit.u;
      hit.v = rh.hit.v;
    }
  }
}

void EmbreeScene::occluded(std::span<const MeshRay> rays, std::span<std::uint8_t> occluded) const {
  ADF_CHECK(rays.size() == occluded.size(), "EmbreeScene::occluded: rays and results differ in size");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  std::array<RTCRay, kBatch> buffer;
  for (std::size_t begin = 0; begin < rays.size(); begin += kBatch) {
    const std::size_t count = std::min(kBatch, rays.size() - begin);
    for (std::size_t i = 0; i < count; ++i) {
      const MeshRay& r = rays[begin + i];
      fill_ray(buffer[i], r.origin, r.direction, r.t_near, r.t_far);
    }
    if (impl_->stream_supported) {
      rtcOccluded1M(impl_->scene, &context, buffer.data(), static_cast<unsigned>(count), sizeof(RTCRay));
    } else {
      for (std::size_t i = 0; i < count; ++i) rtcOccluded1(impl_->scene, &context, &buffer[i]);
    }
    for (std::size_t i = 0; i < count; ++i) occluded[begin + i] = buffer[i].tfar < 0.0f ? 1 : 0;
  }
}

}  // namespace adf
