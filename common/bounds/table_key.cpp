// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/table_key.h"

#include <cstdio>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "common/scene/mesh_hash.h"

namespace caustics::bounds {
namespace {

void field(std::string& out, const char* name, double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", v + 0.0);  // -0 prints as 0
    out += name;
    out += '=';
    out += text;
    out += '\n';
}

void field(std::string& out, const char* name, const Vec3& v) {
    char text[128];
    std::snprintf(text, sizeof text, "%.17g %.17g %.17g", v.x + 0.0, v.y + 0.0, v.z + 0.0);
    out += name;
    out += '=';
    out += text;
    out += '\n';
}

void field(std::string& out, const char* name, const std::string& v) {
    out += name;
    out += '=';
    out += v;
    out += '\n';
}

}  // namespace

BoundParams bound_params_of(const scene::Scene& scene) {
    BoundParams p;
    p.alpha = scene.caustics.alpha;
    p.sigma = scene.caustics.sigma;
    p.min_box = scene.caustics.min_box;
    p.tolerance = scene.caustics.tolerance;
    return p;
}

std::vector<int> specular_objects_for(const scene::Scene& scene, scene::Chain chain) {
    const auto wanted = chain == scene::Chain::R ? scene::MaterialType::conductor
                                                 : scene::MaterialType::dielectric;
    std::vector<int> out;
    for (std::size_t o = 0; o < scene.objects.size(); ++o)
        if (scene.material_of(o).type == wanted && !scene.objects[o].receiver)
            out.push_back(static_cast<int>(o));
    return out;
}

std::string describe_table_key(const scene::Scene& scene, const TableSpec& spec,
                               const BoundParams& params) {
    std::string out;
    field(out, "table_format", std::to_string(table::k_table_format_version));
    field(out, "bounder", std::to_string(k_bounder_version));
    field(out, "chain", std::string(scene::chain_name(spec.chain)));
    field(out, "light", scene.lights[static_cast<std::size_t>(spec.light)].position);
    const auto& quad = scene.receivers[static_cast<std::size_t>(spec.receiver)].quad;
    field(out, "receiver_origin", quad.origin);
    field(out, "receiver_edge_u", quad.edge_u);
    field(out, "receiver_edge_v", quad.edge_v);
    field(out, "grid_resolution", std::to_string(scene.caustics.grid_resolution));
    field(out, "alpha", params.alpha);
    field(out, "sigma", params.sigma);
    field(out, "min_box", params.min_box);
    field(out, "tolerance", params.tolerance);
    field(out, "sign_split_min_area", params.sign_split_min_area);
    field(out, "min_irradiance_floor", params.min_irradiance_floor);
    field(out, "max_nodes_per_triangle", static_cast<double>(params.max_nodes_per_triangle));
    for (int o : specular_objects_for(scene, spec.chain)) {
        const auto object = static_cast<std::size_t>(o);
        field(out, "object", std::to_string(o));
        field(out, "mesh", scene::hash_mesh(scene.mesh_of(object)).to_hex());
        if (spec.chain == scene::Chain::T)
            field(out, "ior", scene.material_of(object).ior);
    }
    return out;
}

table::TableKey table_key(const scene::Scene& scene, const TableSpec& spec,
                          const BoundParams& params) {
    const std::string text = describe_table_key(scene, spec, params);
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, h);
    table::TableKey key{};
    for (std::size_t k = 0; k < key.size(); ++k)
        key[k] = canonical.digest[k];
    return key;
}

}  // namespace caustics::bounds
