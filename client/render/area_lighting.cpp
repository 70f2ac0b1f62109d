// SPDX-License-Identifier: Apache-2.0
#include "client/render/area_lighting.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "client/render/area_light.h"
#include "client/render/caustic_estimator.h"

namespace caustics::render {

Spectrum area_direct_irradiance(const scene::Scene& scene, const EmbreeScene& embree,
                                const Vec3& x, const Vec3& n, double side, SampleRng& rng) {
    Spectrum sum(0.0);
    for (const scene::AreaLight& light : scene.area_lights) {
        const double xi1 = rng.uniform(), xi2 = rng.uniform();
        const AreaLightSample y = sample_area_light(light, xi1, xi2);
        const Vec3 d = y.point - x;
        const double d2 = glm::dot(d, d);
        if (!(d2 > 0.0))
            continue;
        const Vec3 w = d / std::sqrt(d2);
        const double cos_x = glm::dot(w, n) * side;
        const double cos_l = emission_cosine(y, -w);
        if (!(cos_x > 0.0) || !(cos_l > 0.0) || embree.occluded(x, y.point, k_shadow_epsilon))
            continue;
        sum += light.radiance * (cos_x * cos_l * y.area / d2);
    }
    return sum;
}

}  // namespace caustics::render
