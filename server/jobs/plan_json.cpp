// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/plan_json.h"

#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "common/bounds/table_key.h"

namespace caustics::jobs {
namespace {

using nlohmann::json;

json vec_json(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

Vec3 vec_of(const json& j) {
    if (!j.is_array() || j.size() != 3)
        throw std::invalid_argument("expected [x, y, z]");
    return Vec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

}  // namespace

std::string plan_to_json(const bounds::TablePlan& s) {
    json objects = json::array();
    for (const bounds::PlanObject& o : s.objects) {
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
    json params = json::object();
    bounds::for_each_bound_param(s.params, [&](const bounds::BoundParamInfo& info,
                                               const auto& value) { params[info.name] = value; });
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
        {"params", params}};
    return j.dump();
}

Result<bounds::TablePlan> plan_from_json(std::string_view text) {
    const json j = json::parse(text.begin(), text.end(), nullptr, false);
    if (j.is_discarded())
        return fail(ErrorCode::invalid_argument, "stored job spec: malformed JSON");
    try {
        bounds::TablePlan s;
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
            bounds::PlanObject so;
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
        bounds::for_each_bound_param(s.params, [&](const bounds::BoundParamInfo& info, auto& value) {
            value = p.at(info.name).get<std::remove_reference_t<decltype(value)>>();
        });
        CAUSTICS_TRY(bounds::validate_plan(s));
        s.key = bounds::table_key(s);
        return s;
    } catch (const std::exception& e) {
        return fail(ErrorCode::invalid_argument, std::string("stored job spec: ") + e.what());
    }
}

}  // namespace caustics::jobs
