// SPDX-License-Identifier: Apache-2.0
#include "client/cli/scene_summary.h"

#include <cstdio>
#include <string_view>

#include "common/bounds/bound_params.h"
#include "common/scene/mesh_hash.h"

namespace caustics::cli {
namespace {

std::string_view material_type_name(scene::MaterialType type) {
    switch (type) {
    case scene::MaterialType::diffuse: return "diffuse";
    case scene::MaterialType::conductor: return "conductor";
    case scene::MaterialType::dielectric: return "dielectric";
    }
    return "?";
}

template <typename... Args>
void append(std::string& out, const char* format, Args... args) {
    char line[512];
    std::snprintf(line, sizeof line, format, args...);
    out += line;
}

}  // namespace

std::string summarize_scene(const scene::Scene& s) {
    std::string out;
    append(out, "scene: %s\n", s.display_name.c_str());
    append(out, "lights: %zu point light(s)\n", s.lights.size());
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        const auto& light = s.lights[l];
        append(out, "  light %zu at (%g, %g, %g), intensity (%g, %g, %g) W/sr\n", l,
               light.position.x, light.position.y, light.position.z, light.intensity.x,
               light.intensity.y, light.intensity.z);
    }
    if (!s.area_lights.empty())
        append(out, "area lights: %zu (caustics solved over all triangles, P = 1: no "
                    "area-light bounds yet)\n", s.area_lights.size());
    for (std::size_t l = 0; l < s.area_lights.size(); ++l) {
        const auto& a = s.area_lights[l];
        if (a.shape == scene::AreaLightShape::quad)
            append(out, "  area light %zu: quad at (%g, %g, %g), edges (%g, %g, %g) (%g, %g, "
                        "%g), radiance (%g, %g, %g) W/(m^2 sr)\n", l, a.quad.origin.x,
                   a.quad.origin.y, a.quad.origin.z, a.quad.edge_u.x, a.quad.edge_u.y,
                   a.quad.edge_u.z, a.quad.edge_v.x, a.quad.edge_v.y, a.quad.edge_v.z,
                   a.radiance.x, a.radiance.y, a.radiance.z);
        else
            append(out, "  area light %zu: sphere at (%g, %g, %g), radius %g, radiance (%g, "
                        "%g, %g) W/(m^2 sr)\n", l, a.center.x, a.center.y, a.center.z,
                   a.radius, a.radiance.x, a.radiance.y, a.radiance.z);
    }
    append(out, "objects: %zu\n", s.objects.size());
    for (std::size_t o = 0; o < s.objects.size(); ++o) {
        const auto& object = s.objects[o];
        const auto& material = s.material_of(o);
        const auto& mesh = s.mesh_of(o);
        const std::string what = object.kind == scene::ObjectKind::mesh
                                     ? "mesh " + object.mesh_source
                                     : std::string("quad");
        append(out, "  object %zu: %s, %s material \"%s\"%s%s\n", o, what.c_str(),
               std::string(material_type_name(material.type)).c_str(),
               material.name.c_str(), object.receiver ? ", receiver" : "",
               object.two_sided ? ", two-sided" : "");
        append(out, "    %zu triangles (%zu degenerate, skipped), hash %s\n",
               mesh.triangle_count(), mesh.stats.degenerate_triangles,
               scene::hash_mesh(mesh).to_hex().c_str());
    }
    append(out, "receivers: %zu, grid %d x %d\n", s.receivers.size(),
           s.caustics.grid_resolution, s.caustics.grid_resolution);
    for (std::size_t r = 0; r < s.receivers.size(); ++r) {
        const auto& quad = s.receivers[r].quad;
        const Vec3 n = quad.normal() + Vec3(0.0);  // prints -0 as 0
        append(out, "  receiver %zu: object %zu, area %g m^2, normal (%g, %g, %g)\n", r,
               s.receivers[r].object, quad.area(), n.x, n.y, n.z);
    }
    out += "bounding parameters:";
    const char* separator = " ";
    const bounds::BoundParams params = bounds::bound_params_of(s);
    bounds::for_each_bound_param(params, [&](const bounds::BoundParamInfo& info, const auto& value) {
        append(out, "%s%s %.10g", separator, info.name, static_cast<double>(value));
        separator = ", ";
    });
    out += "\n";
    out += scene::describe(s.effects);
    if (!s.warnings.empty()) {
        append(out, "warnings: %zu\n", s.warnings.size());
        for (const auto& w : s.warnings)
            append(out, "  %s\n", w.c_str());
    }
    return out;
}

}  // namespace caustics::cli
