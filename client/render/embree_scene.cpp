// SPDX-License-Identifier: Apache-2.0
// EmbreeScene: float BVH queries through Embree 3, refined in double on the hit triangle.
#include "client/render/embree_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

namespace caustics::render {

namespace {

const char* error_name(RTCError code) {
    switch (code) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
    }
    return "RTC_ERROR_?";
}

// Largest finite float; vertices beyond it cannot be represented.
constexpr double k_float_max = static_cast<double>(std::numeric_limits<float>::max());

// Rounds a non-negative t down / up to a float so the float interval contains the
// double one.
float float_down(double t) {
    if (!(t < k_float_max))
        return std::numeric_limits<float>::max();
    float f = static_cast<float>(t);
    if (static_cast<double>(f) > t)
        f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return f;
}
float float_up(double t) {
    if (!(t < k_float_max))
        return std::numeric_limits<float>::infinity();
    float f = static_cast<float>(t);
    if (static_cast<double>(f) < t)
        f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double max_abs(const Vec3& v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

void init_ray(RTCRay& ray, const Vec3& origin, const Vec3& dir, float tnear, float tfar) {
    ray.org_x = static_cast<float>(origin.x);
    ray.org_y = static_cast<float>(origin.y);
    ray.org_z = static_cast<float>(origin.z);
    ray.dir_x = static_cast<float>(dir.x);
    ray.dir_y = static_cast<float>(dir.y);
    ray.dir_z = static_cast<float>(dir.z);
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
}

}  // namespace

// The first error message Embree reported through the callback (guarded: the callback
// may run on Embree's build threads).
struct ErrorSink {
    std::mutex mutex;
    std::string first;
    bool any = false;
};

struct EmbreeScene::Device {
    ErrorSink errors;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    ~Device() {
        if (scene != nullptr)
            rtcReleaseScene(scene);
        if (device != nullptr)
            rtcReleaseDevice(device);
    }

    static void on_error(void* user, RTCError code, const char* message) {
        auto* sink = static_cast<ErrorSink*>(user);
        const std::lock_guard<std::mutex> lock(sink->mutex);
        if (!sink->any) {
            sink->any = true;
            sink->first = std::string(error_name(code)) + ": " +
                          (message != nullptr ? message : "(no message)");
        }
    }

    // Returns the error to report if Embree signalled one (callback or error code).
    std::optional<std::string> take_error() {
        {
            const std::lock_guard<std::mutex> lock(errors.mutex);
            if (errors.any)
                return errors.first;
        }
        const RTCError code = rtcGetDeviceError(device);
        if (code != RTC_ERROR_NONE)
            return std::string(error_name(code));
        return std::nullopt;
    }
};

Result<EmbreeScene> EmbreeScene::build(const scene::Scene& scene,
                                       std::string_view device_config) {
    const std::string where = "embree scene (" + scene.display_name + "): ";
    EmbreeScene out;
    out.m_device = std::make_unique<Device>();
    Device& dev = *out.m_device;

    const std::string config(device_config);
    dev.device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (dev.device == nullptr) {
        return fail(ErrorCode::internal,
                    where + "rtcNewDevice failed: " +
                        error_name(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(dev.device, &Device::on_error, &dev.errors);

    dev.scene = rtcNewScene(dev.device);
    if (dev.scene == nullptr) {
        auto err = dev.take_error();
        return fail(ErrorCode::internal,
                    where + "rtcNewScene failed: " + err.value_or("unknown error"));
    }
    // Robust traversal: no fast-path culling that can lose hits near edges or far away.
    rtcSetSceneFlags(dev.scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(dev.scene, RTC_BUILD_QUALITY_HIGH);

    out.m_meshes = scene.meshes;
    out.m_objects.resize(scene.objects.size());
    for (std::size_t id = 0; id < scene.objects.size(); ++id) {
        const std::size_t mesh_index = scene.objects[id].mesh_index;
        if (mesh_index >= out.m_meshes.size()) {
            return fail(ErrorCode::internal, where + "objects[" + std::to_string(id) +
                                                 "]: mesh index out of range");
        }
        out.m_objects[id].mesh = mesh_index;
        const geometry::Mesh& mesh = out.m_meshes[mesh_index];
        if (mesh.triangles.empty() || mesh.positions.empty())
            continue;
        if (mesh.triangles.size() > std::numeric_limits<unsigned>::max() ||
            mesh.positions.size() > std::numeric_limits<std::uint32_t>::max()) {
            return fail(ErrorCode::invalid_argument,
                        where + "objects[" + std::to_string(id) + "]: mesh too large");
        }
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            const Vec3& p = mesh.positions[i];
            if (!finite(p) || max_abs(p) >= k_float_max) {
                return fail(ErrorCode::invalid_argument,
                            where + "objects[" + std::to_string(id) + "] (" + mesh.name +
                                "): vertex " + std::to_string(i) +
                                " is not finite or not representable as float");
            }
        }

        RTCGeometry geom = rtcNewGeometry(dev.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (geom == nullptr) {
            auto err = dev.take_error();
            return fail(ErrorCode::internal,
                        where + "rtcNewGeometry failed: " +
                            err.value_or("unknown error"));
        }
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), mesh.positions.size()));
        auto* indices = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), mesh.triangles.size()));
        if (vertices == nullptr || indices == nullptr) {
            rtcReleaseGeometry(geom);
            auto err = dev.take_error();
            return fail(ErrorCode::internal, where + "rtcSetNewGeometryBuffer failed: " +
                                                 err.value_or("unknown error"));
        }
        // Round to nearest: the float triangle is within half an ulp per coordinate.
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            vertices[3 * i + 0] = static_cast<float>(mesh.positions[i].x);
            vertices[3 * i + 1] = static_cast<float>(mesh.positions[i].y);
            vertices[3 * i + 2] = static_cast<float>(mesh.positions[i].z);
        }
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            const auto& tri = mesh.triangles[t];
            if (tri[0] >= mesh.positions.size() || tri[1] >= mesh.positions.size() ||
                tri[2] >= mesh.positions.size()) {
                rtcReleaseGeometry(geom);
                return fail(ErrorCode::internal, where + "objects[" + std::to_string(id) +
                                                     "]: triangle " + std::to_string(t) +
                                                     " indexes past the vertices");
            }
            // A degenerate triangle keeps its primID but collapses to a point that
            // Embree never reports.
            const bool skip = t < mesh.degenerate.size() && mesh.degenerate[t] != 0;
            for (int c = 0; c < 3; ++c)
                indices[3 * t + static_cast<std::size_t>(c)] =
                    skip ? tri[0] : tri[static_cast<std::size_t>(c)];
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(dev.scene, geom, static_cast<unsigned>(id));
        rtcReleaseGeometry(geom);  // the scene holds its reference
        out.m_objects[id].attached = true;
        if (auto err = dev.take_error()) {
            return fail(ErrorCode::internal, where + "objects[" + std::to_string(id) +
                                                 "]: " + *err);
        }
    }
    rtcCommitScene(dev.scene);
    if (auto err = dev.take_error())
        return fail(ErrorCode::internal, where + "rtcCommitScene: " + *err);
    return out;
}

EmbreeScene::EmbreeScene(EmbreeScene&& other) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&& other) noexcept = default;
EmbreeScene::~EmbreeScene() = default;

double EmbreeScene::min_offset(const Vec3& p) {
    constexpr double ulp = static_cast<double>(std::numeric_limits<float>::epsilon());
    return 64.0 * ulp * std::max(1.0, max_abs(p));
}

double EmbreeScene::offset_for(const Vec3& from, const Vec3& to, double epsilon) {
    const double m = std::max(max_abs(from), max_abs(to));
    const double floor = std::max(min_offset(from), min_offset(to));
    return std::max(std::abs(epsilon) * std::max(1.0, m), floor);
}

std::optional<Hit> EmbreeScene::intersect(const Vec3& origin, const Vec3& dir,
                                          double t_min, double t_max) const {
    if (!finite(origin) || !finite(dir) || std::isnan(t_min) || std::isnan(t_max))
        return std::nullopt;
    if (dir.x == 0.0 && dir.y == 0.0 && dir.z == 0.0)
        return std::nullopt;
    t_min = std::max(t_min, 0.0);
    if (t_max < t_min)
        return std::nullopt;

    float tnear = float_down(t_min);
    const float tfar = float_up(t_max);
    // A float hit whose double refinement falls below t_min is re-queried past it; one
    // or two rounds suffice, the bound only guards against pathological input.
    for (int round = 0; round < 8; ++round) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh;
        init_ray(rh.ray, origin, dir, tnear, tfar);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(m_device->scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
            return std::nullopt;

        Hit hit;
        hit.object = rh.hit.geomID;
        hit.triangle = rh.hit.primID;
        const geometry::Mesh& mesh = m_meshes[m_objects[hit.object].mesh];
        const Vec3 p0 = mesh.position(hit.triangle, 0);
        const Vec3 e1 = mesh.position(hit.triangle, 1) - p0;
        const Vec3 e2 = mesh.position(hit.triangle, 2) - p0;
        const Vec3 n = glm::cross(e1, e2);
        const double denom = glm::dot(dir, n);
        double t = static_cast<double>(rh.ray.tfar);
        double u = static_cast<double>(rh.hit.u);
        double v = static_cast<double>(rh.hit.v);
        if (denom != 0.0 && std::isfinite(denom)) {
            // Moller-Trumbore in double on the chosen triangle (Cramer's rule).
            const Vec3 s = origin - p0;
            const Vec3 q = glm::cross(s, e1);
            const Vec3 pv = glm::cross(dir, e2);
            const double det = glm::dot(e1, pv);
            if (det != 0.0) {
                const double inv = 1.0 / det;
                u = glm::dot(s, pv) * inv;
                v = glm::dot(dir, q) * inv;
                t = glm::dot(e2, q) * inv;
            }
        }
        if (t < t_min) {
            const float next =
                std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity());
            if (!(next > tnear) || next > tfar)
                return std::nullopt;
            tnear = next;
            continue;
        }
        if (t > t_max)
            return std::nullopt;
        u = std::clamp(u, 0.0, 1.0);
        v = std::clamp(v, 0.0, 1.0);
        if (u + v > 1.0) {
            const double sum = u + v;
            u /= sum;
            v /= sum;
        }
        const double w = 1.0 - u - v;
        hit.t = t;
        hit.barycentric = Vec2(u, v);
        hit.point = p0 + u * e1 + v * e2;
        const double len = glm::length(n);
        hit.geometric_normal = len > 0.0 ? n / len : Vec3(0.0);
        Vec3 ns(0.0);
        if (hit.triangle < mesh.corner_normals.size()) {
            ns = w * mesh.normal(hit.triangle, 0) + u * mesh.normal(hit.triangle, 1) +
                 v * mesh.normal(hit.triangle, 2);
        }
        const double ns_len = glm::length(ns);
        const bool usable = ns_len > 0.0 && std::isfinite(ns_len);
        hit.shading_normal = usable ? ns / ns_len : hit.geometric_normal;
        return hit;
    }
    return std::nullopt;
}

bool EmbreeScene::occluded(const Vec3& from, const Vec3& to, double epsilon) const {
    if (!finite(from) || !finite(to))
        return false;
    const Vec3 d = to - from;
    const double len = glm::length(d);
    const double offset = offset_for(from, to, epsilon);
    if (!(len > 2.0 * offset))
        return false;
    // dir = to - from, so t is the fraction of the segment.
    const double t0 = offset / len;
    const double t1 = 1.0 - offset / len;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray;
    // Round the interval inward: the excluded ends stay excluded in float.
    float tnear = static_cast<float>(t0);
    if (static_cast<double>(tnear) < t0)
        tnear = std::nextafter(tnear, 2.0f);
    float tfar = static_cast<float>(t1);
    if (static_cast<double>(tfar) > t1)
        tfar = std::nextafter(tfar, 0.0f);
    if (!(tfar > tnear))
        return false;
    init_ray(ray, from, d, tnear, tfar);
    rtcOccluded1(m_device->scene, &ctx, &ray);
    // Embree sets tfar to -inf when the ray is occluded.
    return ray.tfar < 0.0f;
}

}  // namespace caustics::render
