// SPDX-License-Identifier: Apache-2.0
// EmbreeScene: the scene's world-space triangles in an Embree BVH (the only Embree user,
// STYLE.md), answering nearest-hit and shadow-ray queries in double precision terms.
//
// Precision. Embree 3 works in single precision: vertices, ray origins and directions are
// rounded to float (relative error 2^-24 per coordinate) and its watertight test is exact
// only for those rounded inputs. Consequences and what this class does about them:
//  - Which triangle is hit is decided in float. Rays passing within about
//    1e-7 * max|coordinate| of an edge may be reported on either neighbour (or, on an
//    open boundary, miss); callers must not depend on edge-exact classification.
//  - t, the barycentrics, the hit point and the normals are recomputed in double on the
//    chosen triangle (ray/plane intersection against the double-precision vertices),
//    so they carry double accuracy for that triangle; the barycentrics are clamped to the
//    triangle (tiny negative values near edges become 0).
//  - A ray leaving a surface must start past the float rounding of the surface, or it can
//    re-hit the triangle it left at t ~ 0. Use t_min >= min_offset(origin) / |dir|, and
//    occluded() offsets both ends by at least min_offset (scale-aware: it grows with the
//    magnitude of the coordinates, since float spacing does).
// Thread safety: after build() the object is immutable; intersect() and occluded() may
// be called concurrently from any number of threads.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/geometry/vec.h"
#include "common/scene/scene.h"
#include "common/util/result.h"

namespace caustics::render {

struct Hit {
    std::size_t object = 0;    // Scene::objects index (Embree geometry id)
    std::size_t triangle = 0;  // CONTRACT.md triangle id in the object's mesh (primID)
    double t = 0.0;            // origin + t * dir is the hit point (dir as given)
    Vec2 barycentric{0.0};     // (u, v): weights of vertices 1 and 2 (vertex 0: 1-u-v)
    Vec3 point{0.0};           // on the double-precision triangle
    Vec3 geometric_normal{0.0};  // normalize(e1 x e2), not flipped toward the ray
    Vec3 shading_normal{0.0};    // normalized interpolation of the corner normals
};

class EmbreeScene {
public:
    // Builds one Embree triangle geometry per object with triangles (geometry id = object
    // id). Degenerate triangles keep their id but can never be hit. Fails (internal) when
    // Embree reports an error through its error callback or a device/scene call fails,
    // and (invalid_argument) on non-finite or float-overflowing vertices. `device_config`
    // is passed to rtcNewDevice (e.g. "threads=2"); empty = Embree's defaults.
    static Result<EmbreeScene> build(const scene::Scene& scene,
                                     std::string_view device_config = {});

    EmbreeScene(EmbreeScene&& other) noexcept;
    EmbreeScene& operator=(EmbreeScene&& other) noexcept;
    EmbreeScene(const EmbreeScene &) = delete;
    EmbreeScene& operator=(const EmbreeScene &) = delete;
    ~EmbreeScene();

    // Returns the nearest hit with t in [t_min, t_max] (t in units of |dir|; dir need not
    // be unit), or nullopt (also for a zero or non-finite dir/origin).
    std::optional<Hit> intersect(const Vec3& origin, const Vec3& dir, double t_min,
                                 double t_max) const;

    // Returns true when some triangle blocks the segment from `from` to `to`, excluding
    // a distance of offset_for(from, to, epsilon) at both ends (so the surfaces the two
    // points lie on do not count). Points closer than twice the offset: false.
    bool occluded(const Vec3& from, const Vec3& to, double epsilon) const;

    // The distance excluded at each end by occluded(): epsilon * max(1, m), but at least
    // min_offset of either point, where m is the largest absolute coordinate of the two.
    static double offset_for(const Vec3& from, const Vec3& to, double epsilon);

    // The smallest safe self-intersection offset at `p`: 64 float ulps of its largest
    // coordinate (and of 1, for points near the origin).
    static double min_offset(const Vec3& p);

    std::size_t object_count() const { return m_objects.size(); }

private:
    struct Device;  // owns the RTCDevice, RTCScene and the error sink
    struct ObjectData {
        std::size_t mesh = 0;  // into m_meshes
        bool attached = false;  // has an Embree geometry (some triangles)
    };

    EmbreeScene() = default;

    std::unique_ptr<Device> m_device;
    std::vector<geometry::Mesh> m_meshes;  // copies of the scene's world-space meshes
    std::vector<ObjectData> m_objects;
};

}  // namespace caustics::render
