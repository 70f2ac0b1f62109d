// SPDX-License-Identifier: Apache-2.0
// Brute-force photon tracing through up to two specular events (the independent check of
// the two-bounce pair pruning and of the light tracer): nearest hit over a plain list of
// triangles (no Embree, no acceleration structure, no bounder code), CONTRACT
// "Admissible vertex" events, then the receiver quad hit.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"

namespace caustics::testing {

enum class PhotonMaterial { conductor, dielectric };

// One triangle of the photon scene: corners, corner shading normals (any length;
// interpolated linearly in the barycentrics, normalized where a direction is needed),
// material and, for a dielectric, the index of refraction of its object (air outside).
struct PhotonTriangle {
    std::array<Vec3, 3> p{};
    std::array<Vec3, 3> n{};
    PhotonMaterial material = PhotonMaterial::conductor;
    Real ior = 1.5;
};

// Appends the non-degenerate triangles of `mesh` with one material; returns the index
// map (appended position -> mesh triangle id).
std::vector<std::uint32_t> append_mesh(std::vector<PhotonTriangle>& scene,
                                       const geometry::Mesh& mesh, PhotonMaterial material,
                                       Real ior = 1.5);

enum class PhotonEnd {
    receiver,      // hit the receiver quad (after `events` specular events)
    escaped,       // hit nothing
    inadmissible,  // hit a conductor from its back side (no R there: absorbed)
    total_internal_reflection,
    third_event,  // a specular triangle after the last allowed event
};

struct PhotonVertex {
    std::uint32_t triangle = 0;  // index into the scene list
    bool reflection = false;     // R (conductor) or T (dielectric)
    bool entering = true;        // T: from the shading-normal side (eta = 1 / ior)
    Vec3 x{0.0};
    Real u = 0.0, v = 0.0;  // barycentrics of x
};

struct PhotonPath {
    int events = 0;
    std::array<PhotonVertex, 2> vertex{};
    PhotonEnd end = PhotonEnd::escaped;
    Real u3 = 0.0, v3 = 0.0;      // receiver coordinates (end == receiver)
    bool receiver_front = false;  // arrived from the side of edge_u x edge_v
};

struct PhotonOptions {
    int max_events = 2;
    // R also requires the light on the geometric side the shading normal points to,
    // (g . w_prev)(g . n) > 0, as single-bounce R (path_geometry.cpp). Off: the weaker
    // rule (shading normal only), a superset of paths.
    bool geometric_side_rule = true;
    // After the last allowed event the ray goes to the receiver plane through every
    // triangle (visibility 1 on the last segment, as the bound tables take it: an occluded
    // pair still needs its entry); off: a triangle in front ends it (third_event).
    bool last_segment_unoccluded = false;
};

// Traces the photon leaving `light` along `direction` (any length). Events: the nearest
// hit (ray parameter > 1e-9 of the scene scale, never the triangle just left) over all
// triangles and the receiver. At a conductor: R if the incoming ray is on the front side
// of the shading normal n (n . d < 0) [and of the geometric side rule], else absorbed;
// d' = d - 2 (n^ . d) n^. At a dielectric: always refraction (the chain geometry only;
// no Fresnel choice), entering iff n . d < 0 (eta = 1 / ior, else ior, normal flipped),
// t = eta d + (eta c - sqrt(k)) m, k < 0 is total internal reflection (ends the photon).
// The receiver is a closed parallelogram (u3, v3 in [0, 1]^2), hit from either side.
PhotonPath trace_photon(std::span<const PhotonTriangle> scene, const Vec3& light,
                        const Vec3& direction, const geometry::Receiver& receiver,
                        const PhotonOptions& options = {});

// Returns a unit direction from `light` uniformly distributed over the cone that holds
// the sphere (centre, radius); (xi1, xi2) in [0, 1)^2. The light must lie outside it.
Vec3 direction_towards_sphere(const Vec3& light, const Vec3& centre, Real radius, Real xi1,
                              Real xi2);

}  // namespace caustics::testing
