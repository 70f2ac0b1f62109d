// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/scene_slice.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "common/bounds/table_compute.h"
#include "common/scene/coordinate_limit.h"

namespace caustics::jobs {
namespace {

using nlohmann::json;

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

tl::unexpected<Error> bad(const std::string& field, const std::string& what) {
    return fail(ErrorCode::invalid_argument, "precompute spec: " + field + ": " + what);
}

Result<void> check_vec(const Vec3& v, const std::string& field) {
    if (!finite(v))
        return bad(field, "not finite");
    return {};
}

// Positions and edges: finite and within the scene coordinate limit (one rule with the
// scene parser: common/scene/coordinate_limit.h).
Result<void> check_point(const Vec3& v, const std::string& field) {
    CAUSTICS_TRY(check_vec(v, field));
    if (!scene::within_coordinate_limit(v))
        return bad(field, scene::coordinate_limit_message());
    return {};
}

// The rules are the scene parser's (bounds::check_bound_params): one rule, one place.
Result<void> check_params(const bounds::BoundParams& p) {
    if (const auto problem = bounds::check_bound_params(p))
        return bad("params." + problem->field, problem->rule);
    return {};
}

Result<void> check_material(const SliceMaterial& m, scene::Chain chain,
                            const std::string& field) {
    if (chain == scene::Chain::R) {
        if (m.type != scene::MaterialType::conductor)
            return bad(field, "an R table needs conductor objects");
        CAUSTICS_TRY(check_vec(m.eta, field + ".eta"));
        CAUSTICS_TRY(check_vec(m.k, field + ".k"));
        if (!(m.eta.x > 0 && m.eta.y > 0 && m.eta.z > 0))
            return bad(field + ".eta", "must be > 0");
        if (!(m.k.x >= 0 && m.k.y >= 0 && m.k.z >= 0))
            return bad(field + ".k", "must be >= 0");
    } else {
        if (m.type != scene::MaterialType::dielectric)
            return bad(field, "a T table needs dielectric objects");
        if (!std::isfinite(m.ior) || !(m.ior > 0.0))
            return bad(field + ".ior", "must be finite and > 0");
    }
    return {};
}

json vec_json(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

Vec3 vec_of(const json& j) {
    if (!j.is_array() || j.size() != 3)
        throw std::invalid_argument("expected [x, y, z]");
    return Vec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

}  // namespace

SliceSpec slice_of_scene(const scene::Scene& scene, const bounds::TableSpec& spec,
                         const bounds::BoundParams& params) {
    SliceSpec s;
    s.chain = spec.chain;
    s.light_index = static_cast<std::uint32_t>(spec.light);
    s.light_position = scene.lights[static_cast<std::size_t>(spec.light)].position;
    const auto& r = scene.receivers[static_cast<std::size_t>(spec.receiver)];
    s.receiver = SliceReceiver{static_cast<std::uint32_t>(spec.receiver), r.quad, r.two_sided};
    for (int o : bounds::specular_objects_for(scene, spec.chain)) {
        const auto object = static_cast<std::size_t>(o);
        const scene::Material& m = scene.material_of(object);
        SliceObject so;
        so.object_id = static_cast<std::uint32_t>(o);
        so.mesh_hash = scene::hash_mesh(scene.mesh_of(object));
        so.material = SliceMaterial{m.type, m.eta, m.k, m.ior};
        so.two_sided = scene.objects[object].two_sided;
        s.objects.push_back(so);
    }
    s.grid_resolution = scene.caustics.grid_resolution;
    s.params = params;
    return s;
}

Result<void> validate_slice(const SliceSpec& s) {
    if (s.chain != scene::Chain::R && s.chain != scene::Chain::T)
        return bad("chain", std::string(scene::chain_name(s.chain)) +
                                ": two-bounce chains are not computed yet (R and T only)");
    if (s.light_index > k_max_slice_index)
        return bad("light_index", "above " + std::to_string(k_max_slice_index));
    CAUSTICS_TRY(check_point(s.light_position, "light_position"));
    if (s.receiver.index > k_max_slice_index)
        return bad("receiver.receiver_index", "above " + std::to_string(k_max_slice_index));
    CAUSTICS_TRY(check_point(s.receiver.quad.origin, "receiver.origin"));
    CAUSTICS_TRY(check_point(s.receiver.quad.edge_u, "receiver.edge_u"));
    CAUSTICS_TRY(check_point(s.receiver.quad.edge_v, "receiver.edge_v"));
    if (s.receiver.quad.is_degenerate())
        return bad("receiver", "zero-area quad (edge_u x edge_v vanishes)");
    if (s.objects.empty())
        return bad("objects", "no specular object");
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
        const std::string field = "objects[" + std::to_string(k) + "]";
        const SliceObject& o = s.objects[k];
        if (o.object_id > k_max_slice_index)
            return bad(field + ".object_id", "above " + std::to_string(k_max_slice_index));
        if (k > 0 && o.object_id <= s.objects[k - 1].object_id)
            return bad(field + ".object_id", "object ids must be strictly increasing");
        CAUSTICS_TRY(check_material(o.material, s.chain, field + ".material"));
    }
    if (s.grid_resolution < 1 || s.grid_resolution > bounds::k_max_bounds_res)
        return bad("grid_resolution",
                   std::to_string(s.grid_resolution) + " is outside [1, " +
                       std::to_string(bounds::k_max_bounds_res) + "]");
    return check_params(s.params);
}

std::vector<scene::MeshHash> slice_mesh_hashes(const SliceSpec& slice) {
    std::vector<scene::MeshHash> out;
    out.reserve(slice.objects.size());
    for (const SliceObject& o : slice.objects)
        out.push_back(o.mesh_hash);
    return out;
}

bounds::TableSpec table_spec_of(const SliceSpec& slice) {
    return bounds::TableSpec{slice.chain, static_cast<int>(slice.light_index),
                             static_cast<int>(slice.receiver.index)};
}

Result<scene::Scene> build_scene(const SliceSpec& s, std::vector<geometry::Mesh> meshes) {
    CAUSTICS_TRY(validate_slice(s));
    if (meshes.size() != s.objects.size())
        return fail(ErrorCode::invalid_argument,
                    "precompute spec: " + std::to_string(s.objects.size()) +
                        " objects but " + std::to_string(meshes.size()) + " meshes");
    scene::Scene sc;
    sc.display_name = "precompute spec";
    sc.lights.resize(s.light_index + 1u);
    sc.lights[s.light_index].position = s.light_position;
    // Material 0: the placeholder (diffuse); material k + 1: that of slice object k.
    sc.materials.push_back(scene::Material{"placeholder", scene::MaterialType::diffuse});
    // Mesh 0: the empty placeholder mesh; mesh k + 1: that of slice object k.
    sc.meshes.emplace_back();
    sc.meshes[0].name = "placeholder";
    const std::uint32_t object_count = s.objects.back().object_id + 1u;
    sc.objects.resize(object_count);  // diffuse placeholders, mesh 0, material 0
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
        const SliceObject& o = s.objects[k];
        scene::Material m;
        m.name = "object " + std::to_string(o.object_id);
        m.type = o.material.type;
        m.eta = o.material.eta;
        m.k = o.material.k;
        m.ior = o.material.ior;
        sc.materials.push_back(m);
        meshes[k].name = "mesh " + o.mesh_hash.to_hex();
        sc.meshes.push_back(std::move(meshes[k]));
        scene::Object& obj = sc.objects[o.object_id];
        obj.mesh_index = k + 1;
        obj.material = k + 1;
        obj.two_sided = o.two_sided;
    }
    sc.receivers.resize(s.receiver.index + 1u);
    scene::SceneReceiver& r = sc.receivers[s.receiver.index];
    r.quad = s.receiver.quad;
    r.two_sided = s.receiver.two_sided;
    r.material = 0;
    r.object = object_count;  // not an object of the rebuilt scene; only the quad is used
    sc.caustics.effects_auto = false;
    sc.caustics.explicit_effects = {s.chain};
    sc.caustics.grid_resolution = s.grid_resolution;
    sc.caustics.alpha = s.params.alpha;
    sc.caustics.sigma = s.params.sigma;
    sc.caustics.min_box = s.params.min_box;
    sc.caustics.tolerance = s.params.tolerance;
    sc.effects.automatic = false;
    sc.effects.chains = {s.chain};
    sc.effects.reasons = {"requested"};
    return sc;
}

std::string slice_to_json(const SliceSpec& s) {
    json objects = json::array();
    for (const SliceObject& o : s.objects) {
        json m = {{"type", o.material.type == scene::MaterialType::conductor ? "conductor"
                                                                              : "dielectric"}};
        if (o.material.type == scene::MaterialType::conductor) {
            m["eta"] = vec_json(o.material.eta);
            m["k"] = vec_json(o.material.k);
        } else {
            m["ior"] = o.material.ior;
        }
        objects.push_back({{"object_id", o.object_id},
                           {"mesh_hash", o.mesh_hash.to_hex()},
                           {"material", m},
                           {"two_sided", o.two_sided}});
    }
    const bounds::BoundParams& p = s.params;
    const json j = {
        {"chain", std::string(scene::chain_name(s.chain))},
        {"light_index", s.light_index},
        {"light_position", vec_json(s.light_position)},
        {"receiver",
         {{"receiver_index", s.receiver.index},
          {"origin", vec_json(s.receiver.quad.origin)},
          {"edge_u", vec_json(s.receiver.quad.edge_u)},
          {"edge_v", vec_json(s.receiver.quad.edge_v)},
          {"two_sided", s.receiver.two_sided}}},
        {"objects", objects},
        {"grid_resolution", s.grid_resolution},
        {"params",
         {{"alpha", p.alpha},
          {"sigma", p.sigma},
          {"min_box", p.min_box},
          {"tolerance", p.tolerance},
          {"sign_split_min_area", p.sign_split_min_area},
          {"min_irradiance_floor", p.min_irradiance_floor},
          {"max_nodes_per_triangle", p.max_nodes_per_triangle}}}};
    return j.dump();
}

Result<SliceSpec> slice_from_json(std::string_view text) {
    const json j = json::parse(text.begin(), text.end(), nullptr, false);
    if (j.is_discarded())
        return fail(ErrorCode::invalid_argument, "stored job spec: malformed JSON");
    try {
        SliceSpec s;
        const auto chain = scene::parse_chain(j.at("chain").get<std::string>());
        if (!chain)
            return fail(ErrorCode::invalid_argument, "stored job spec: unknown chain");
        s.chain = *chain;
        s.light_index = j.at("light_index").get<std::uint32_t>();
        s.light_position = vec_of(j.at("light_position"));
        const json& r = j.at("receiver");
        s.receiver.index = r.at("receiver_index").get<std::uint32_t>();
        s.receiver.quad.origin = vec_of(r.at("origin"));
        s.receiver.quad.edge_u = vec_of(r.at("edge_u"));
        s.receiver.quad.edge_v = vec_of(r.at("edge_v"));
        s.receiver.two_sided = r.at("two_sided").get<bool>();
        for (const json& o : j.at("objects")) {
            SliceObject so;
            so.object_id = o.at("object_id").get<std::uint32_t>();
            const auto hash = scene::MeshHash::from_hex(o.at("mesh_hash").get<std::string>());
            if (!hash)
                return fail(ErrorCode::invalid_argument, "stored job spec: bad mesh hash");
            so.mesh_hash = *hash;
            const json& m = o.at("material");
            if (m.at("type").get<std::string>() == "conductor") {
                so.material.type = scene::MaterialType::conductor;
                so.material.eta = vec_of(m.at("eta"));
                so.material.k = vec_of(m.at("k"));
            } else {
                so.material.type = scene::MaterialType::dielectric;
                so.material.ior = m.at("ior").get<double>();
            }
            so.two_sided = o.at("two_sided").get<bool>();
            s.objects.push_back(so);
        }
        s.grid_resolution = j.at("grid_resolution").get<int>();
        const json& p = j.at("params");
        s.params.alpha = p.at("alpha").get<double>();
        s.params.sigma = p.at("sigma").get<double>();
        s.params.min_box = p.at("min_box").get<double>();
        s.params.tolerance = p.at("tolerance").get<double>();
        s.params.sign_split_min_area = p.at("sign_split_min_area").get<double>();
        s.params.min_irradiance_floor = p.at("min_irradiance_floor").get<double>();
        s.params.max_nodes_per_triangle = p.at("max_nodes_per_triangle").get<long>();
        CAUSTICS_TRY(validate_slice(s));
        return s;
    } catch (const std::exception& e) {
        return fail(ErrorCode::invalid_argument,
                    std::string("stored job spec: ") + e.what());
    }
}

}  // namespace caustics::jobs
