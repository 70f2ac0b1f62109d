// SPDX-License-Identifier: Apache-2.0
#include "client/render/mis_weights.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace caustics::render {

double mis_weight(double own, double other, MisHeuristic heuristic) {
    if (!(other > 0.0))
        return 1.0;  // alone (or the other technique cannot sample this path)
    if (!(own > 0.0))
        return 0.0;
    if (std::isinf(own))
        return std::isinf(other) ? 0.5 : 1.0;
    if (std::isinf(other))
        return 0.0;
    if (heuristic == MisHeuristic::balance)
        return own / (own + other);
    // Power heuristic in the ratio r = other / own (no overflow of the squares).
    const double r = other / own;
    return 1.0 / (1.0 + r * r);
}

double camera_area_density(const Camera& camera, const Vec3& x, const Vec3& normal) {
    const Vec3 to_x = x - camera.eye();
    const double d2 = glm::dot(to_x, to_x);
    if (!(d2 > 0.0))
        return 0.0;
    const Vec3 w = to_x / std::sqrt(d2);
    const double cos_c = glm::dot(w, camera.forward());
    if (!(cos_c > 0.0))
        return 0.0;
    const double cos_x = std::fabs(glm::dot(w, normal));
    return cos_x / (d2 * camera.pixel_area() * cos_c * cos_c * cos_c);
}

double photon_area_density(double photons_per_sr, double branch_probability,
                           double irradiance) {
    return photons_per_sr * branch_probability * irradiance;
}

double bounded_path_weight(MisHeuristic heuristic, double camera_density, double probability,
                           double photons_per_sr, double branch_probability,
                           double irradiance) {
    return mis_weight(camera_density * probability,
                      photon_area_density(photons_per_sr, branch_probability, irradiance),
                      heuristic);
}

double photon_path_weight(MisHeuristic heuristic, double camera_density, double probability,
                          double photons_per_sr, double branch_probability,
                          double irradiance) {
    return mis_weight(photon_area_density(photons_per_sr, branch_probability, irradiance),
                      camera_density * probability, heuristic);
}

std::vector<double> photons_per_steradian(std::uint64_t photons,
                                          const std::vector<double>& solid_angles) {
    std::vector<double> out;
    for (double omega : solid_angles)
        out.push_back(omega > 0.0 ? static_cast<double>(photons) / omega : 0.0);
    return out;
}

}  // namespace caustics::render
