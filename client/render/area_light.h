// SPDX-License-Identifier: Apache-2.0
// Area lights (scene.h AreaLight) for rendering: sampling a point by area, the emitted
// radiance towards a direction, and ray intersection (camera paths see emitters).
//
// Sampling is uniform by area on both shapes (pdf 1 / A):
//  - quad: y = origin + s edge_u + t edge_v, (s, t) uniform in [0, 1]^2, A = |edge_u x
//    edge_v|, normal n = normalize(edge_u x edge_v) (it emits on that side only);
//  - sphere: z = 1 - 2 xi1, phi = 2 pi xi2, y = c + r (sqrt(1 - z^2) cos phi,
//    sqrt(1 - z^2) sin phi, z), A = 4 pi r^2, normal n = (y - c) / r (outwards). Half of
//    the samples face away from a given receiver point and carry 0 (a simple, documented
//    choice; solid-angle sampling of the visible cap would halve that variance).
// A light point y with unit normal n and radiance L is, for a receiver, the point light
// of intensity L cos_l(w) dA, cos_l(w) = max(0, n . w) in direction w: so an estimate with
// one sample y of pdf p = 1 / A weighs the point-light quantity by L max(0, n . w) A.
#pragma once

#include <optional>

#include "client/render/bsdf.h"
#include "common/scene/scene.h"

namespace caustics::render {

struct AreaLightSample {
    Vec3 point{0.0};
    Vec3 normal{0.0};   // unit, the emitting side
    double area = 0.0;  // the light's area: 1 / pdf
};

// Returns the light's surface area (m^2).
double area_light_area(const scene::AreaLight& light);

// Returns the point of `light` for the uniforms (xi1, xi2) in [0, 1)^2, uniform by area.
AreaLightSample sample_area_light(const scene::AreaLight& light, double xi1, double xi2);

// Returns max(0, n . w): the emission cosine of light point (y, n) towards unit w.
inline double emission_cosine(const AreaLightSample& s, const Vec3& w) {
    const double c = s.normal.x * w.x + s.normal.y * w.y + s.normal.z * w.z;
    return c > 0.0 ? c : 0.0;
}

// A ray's hit of an emitter's emitting side.
struct EmitterHit {
    double t = 0.0;
    std::size_t light = 0;  // into Scene::area_lights
};

// Returns the nearest hit in (t_min, t_max) of the ray origin + t dir with the emitting
// side of any area light (a quad hit from behind, or a sphere from inside, emits nothing
// towards the ray and is no hit: emitters occlude nothing). dir need not be unit.
std::optional<EmitterHit> nearest_emitter(const scene::Scene& scene, const Vec3& origin,
                                          const Vec3& dir, double t_min, double t_max);

}  // namespace caustics::render
