// SPDX-License-Identifier: Apache-2.0
#include "client/net/table_spec.h"

#include <map>

namespace caustics::net {

SceneRequests scene_requests(const scene::Scene& scene) {
    SceneRequests out;
    const bounds::BoundParams params = bounds::bound_params_of(scene);
    // One hash per specular object, computed once; meshes deduplicated by hash.
    std::map<int, std::size_t> mesh_of_object;  // object id -> index into out.meshes
    std::map<scene::MeshHash, std::size_t> mesh_by_hash;
    auto mesh_index = [&](int object) {
        if (auto it = mesh_of_object.find(object); it != mesh_of_object.end())
            return it->second;
        const geometry::Mesh& mesh = scene.mesh_of(static_cast<std::size_t>(object));
        const scene::MeshHash hash = scene::hash_mesh(mesh);
        auto [it, inserted] = mesh_by_hash.try_emplace(hash, out.meshes.size());
        if (inserted)
            out.meshes.push_back(
                MeshToSend{hash, &mesh, scene::canonical_mesh_bytes(mesh).size()});
        mesh_of_object.emplace(object, it->second);
        return it->second;
    };
    for (scene::Chain chain : scene.effects.chains) {
        if (chain != scene::Chain::R && chain != scene::Chain::T) {
            out.skipped.push_back(std::string(scene::chain_name(chain)) +
                                  ": two-bounce chains are not implemented yet; no table");
            continue;
        }
        const std::vector<int> objects = bounds::specular_objects_for(scene, chain);
        if (objects.empty())
            continue;
        for (std::size_t l = 0; l < scene.lights.size(); ++l)
            for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
                TableRequest request;
                request.spec = bounds::TableSpec{chain, static_cast<int>(l),
                                                 static_cast<int>(r)};
                request.key = bounds::table_key(scene, request.spec, params);
                request.light_position = scene.lights[l].position;
                request.receiver = scene.receivers[r].quad;
                request.receiver_two_sided = scene.receivers[r].two_sided;
                request.grid_resolution = scene.caustics.grid_resolution;
                request.params = params;
                for (int o : objects) {
                    const auto object = static_cast<std::size_t>(o);
                    const scene::Material& material = scene.material_of(object);
                    SpecularObjectSpec spec;
                    spec.object = o;
                    spec.mesh = mesh_index(o);
                    spec.mesh_hash = out.meshes[spec.mesh].hash;
                    spec.triangle_count = static_cast<std::uint32_t>(
                        scene.mesh_of(object).triangle_count());
                    spec.material = material.type;
                    spec.ior = material.ior;
                    spec.eta = material.eta;
                    spec.k = material.k;
                    spec.two_sided = scene.objects[object].two_sided;
                    request.objects.push_back(spec);
                }
                out.tables.push_back(std::move(request));
            }
    }
    return out;
}

std::string key_hex(const table::TableKey& key) {
    static constexpr char k_digits[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * key.size());
    for (std::uint8_t b : key) {
        out += k_digits[b >> 4];
        out += k_digits[b & 15];
    }
    return out;
}

std::string short_key(const table::TableKey& key) { return key_hex(key).substr(0, 12); }

}  // namespace caustics::net
