// SPDX-License-Identifier: Apache-2.0
#include "client/render/photon_budget.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "client/render/mis_weights.h"

namespace caustics::render {

PilotView pilot_view(const scene::Scene& scene, const EmbreeScene& embree,
                     const Camera& camera, const std::vector<CoveredChain>& covered) {
    std::vector<bool> covered_receiver(scene.receivers.size(), false);
    for (const CoveredChain& c : covered)
        if (c.receiver < covered_receiver.size())
            covered_receiver[c.receiver] = true;
    PilotView out;
    out.pixels = static_cast<std::size_t>(camera.width()) * camera.height();
    double density_sum = 0.0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.generate_ray(x, y, 0.5, 0.5);
            const auto hit = embree.intersect(ray.origin, ray.direction, 0.0,
                                              std::numeric_limits<double>::infinity());
            if (!hit)
                continue;
            const scene::Object& obj = scene.objects[hit->object];
            if (!obj.receiver || obj.receiver_index < 0 ||
                !covered_receiver[static_cast<std::size_t>(obj.receiver_index)])
                continue;
            const scene::SceneReceiver& rec =
                scene.receivers[static_cast<std::size_t>(obj.receiver_index)];
            const Vec3 n = rec.quad.normal();
            if (!(glm::dot(-ray.direction, n) > 0.0) && !rec.two_sided)
                continue;  // its back: no caustic is received there
            ++out.seen;
            density_sum += camera_area_density(camera, hit->point, n);
        }
    if (out.seen > 0)
        out.mean_density = density_sum / static_cast<double>(out.seen);
    return out;
}

std::uint64_t auto_photon_budget(const PilotView& pilot, std::uint64_t k_max) {
    const double n = std::round(k_auto_photons_per_seen_pixel * static_cast<double>(pilot.seen));
    return static_cast<std::uint64_t>(std::min(n, static_cast<double>(k_max)));
}

double balanced_photon_count(const PilotView& pilot, double gamma, double solid_angle) {
    return gamma * solid_angle * pilot.mean_density;
}

}  // namespace caustics::render
