// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/table_key.h"

#include <cstdio>

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::bounds {
namespace {

// "%.17g" of v.
std::string g17_signed(double v) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

// "%.17g", with -0 printed as 0 (the key text).
std::string g17(double v) { return g17_signed(v + 0.0); }

void field(std::string& out, const char* name, const std::string& v) {
    out += name;
    out += '=';
    out += v;
    out += '\n';
}

void field(std::string& out, const char* name, double v) { field(out, name, g17(v)); }

void field(std::string& out, const char* name, const Vec3& v) {
    field(out, name, g17(v.x) + " " + g17(v.y) + " " + g17(v.z));
}

}  // namespace

std::string describe_table_key(const TablePlan& plan) {
    std::string out;
    field(out, "table_format", std::to_string(table::k_table_format_version));
    field(out, "bounder", std::to_string(k_bounder_version));
    if (table::is_two_bounce(plan.chain))
        field(out, "pair_bounder", std::to_string(k_pair_bounder_version));
    field(out, "chain", std::string(scene::chain_name(plan.chain)));
    field(out, "light", plan.light_position);
    field(out, "receiver_origin", plan.receiver.quad.origin);
    field(out, "receiver_edge_u", plan.receiver.quad.edge_u);
    field(out, "receiver_edge_v", plan.receiver.quad.edge_v);
    // Two-bounce bounds may prune by the receiver's facing side (two_vertex_map.h).
    if (table::is_two_bounce(plan.chain))
        field(out, "receiver_two_sided", plan.receiver.two_sided ? "1" : "0");
    field(out, "grid_resolution", std::to_string(plan.grid_resolution));
    for_each_bound_param(plan.params, [&](const BoundParamInfo& info, const auto& value) {
        field(out, info.name, static_cast<double>(value));
    });
    const bool two_bounce = table::is_two_bounce(plan.chain);  // (as above)
    for (const PlanObject& o : plan.objects) {
        field(out, "object", std::to_string(o.object_id));
        field(out, "mesh", o.mesh_hash.to_hex());
        const bool dielectric = o.material.type == scene::MaterialType::dielectric;
        // Two-bounce chains: which vertex kind the object holds (RT, TR mix both kinds).
        if (two_bounce)
            field(out, "material", dielectric ? "dielectric" : "conductor");
        if (dielectric)
            field(out, "ior", o.material.ior);
    }
    return out;
}

table::TableKey table_key(const TablePlan& plan) {
    const std::string text = describe_table_key(plan);
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, h);
    table::TableKey key{};
    for (std::size_t k = 0; k < key.size(); ++k)
        key[k] = canonical.digest[k];
    return key;
}

std::string describe_table_key(const scene::Scene& scene, const TableSpec& spec,
                               const BoundParams& params) {
    return describe_table_key(plan_table(scene, spec, params));
}

table::TableKey table_key(const scene::Scene& scene, const TableSpec& spec,
                          const BoundParams& params) {
    return plan_table(scene, spec, params).key;
}

std::string header_parameters_text(const TablePlan& plan) {
    std::string out = "{";
    for_each_bound_param(plan.params, [&](const BoundParamInfo& info, const auto& value) {
        if (info.scene_field)
            out += "\"" + std::string(info.name) + "\": " + g17_signed(static_cast<double>(value)) + ", ";
    });
    out += "\"grid_resolution\": " + std::to_string(plan.grid_resolution) +
           ", \"bounder\": " + std::to_string(k_bounder_version) + "}";
    return out;
}

}  // namespace caustics::bounds
