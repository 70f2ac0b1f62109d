// SPDX-License-Identifier: Apache-2.0
// Terms of one solved caustic path shared by the point-light and area-light caustic
// estimators (caustic_estimator.cpp, area_caustics.cpp): the receiver side it arrives
// on and its Fresnel factor; the per-vertex factor of two-bounce paths (caustic_pairs.cpp).
#pragma once

#include <cmath>

#include <glm/geometric.hpp>

#include "client/render/bsdf.h"
#include "client/render/caustic_estimator.h"
#include "common/scene/scene.h"
#include "common/solve/specular_solve.h"

namespace caustics::render {

// True when light leaving x1 towards x arrives on `side` of the receiver (normal n):
// it arrives on the front iff x1 lies strictly on the front, (x1 - x) . n > 0.
inline bool arrives_on(ReceiverSide side, const Vec3& x1, const Vec3& x, const Vec3& n) {
    const double s = glm::dot(x1 - x, n);
    switch (side) {
    case ReceiverSide::front: return s > 0.0;
    case ReceiverSide::back: return s < 0.0;
    case ReceiverSide::both: return s != 0.0;
    }
    return false;
}

// The Fresnel factor of a path: at a reflection the conductor reflectance per channel
// (complex IOR) against the shading normal; at a refraction the dielectric
// transmittance 1 - F on the incident side, where path.eta is n_i / n_t (1/ior
// entering, ior exiting) and fresnel_dielectric takes n_t / n_i. No eta^2 factor: E_j
// is a flux ratio (integrator.h).
inline Spectrum path_fresnel(const solve::SpecularPath& path, solve::Event event,
                             const scene::Material& mat) {
    if (event == solve::Event::reflection)
        return fresnel_conductor(std::fabs(glm::dot(path.outgoing, path.shading_normal)),
                                 mat.eta, mat.k);
    const double c = std::fabs(glm::dot(path.incident, path.shading_normal));
    return Spectrum(1.0 - fresnel_dielectric(c, 1.0 / path.eta));
}

// The Fresnel factor of one specular vertex of a two-bounce path (the same rules as
// path_fresnel and the light tracer): `incident` the unit direction of travel arriving
// at the vertex, `shading_normal` its unit interpolated normal (not flipped). A
// reflection takes the conductor reflectance per channel; a refraction enters when the
// light comes from the shading-normal side (n_t / n_i = ior, else 1 / ior) and takes
// 1 - F (flux, no eta^2). `branch` is the light tracer's probability of the same event
// (1 - F at a refraction, 1 at a reflection), the q of mis_weights.h.
struct VertexTerms {
    Spectrum fresnel{1.0};
    double branch = 1.0;
};
inline VertexTerms vertex_terms(const Vec3& incident, const Vec3& shading_normal,
                                solve::Event event, const scene::Material& mat) {
    const double cos_n = -glm::dot(incident, shading_normal);  // towards the light
    const double c = std::fmin(1.0, std::fabs(cos_n));
    if (event == solve::Event::reflection)
        return VertexTerms{fresnel_conductor(c, mat.eta, mat.k), 1.0};
    const double f = fresnel_dielectric(c, cos_n > 0.0 ? mat.ior : 1.0 / mat.ior);
    return VertexTerms{Spectrum(1.0 - f), 1.0 - f};
}

}  // namespace caustics::render
