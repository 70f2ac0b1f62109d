// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/plan_meshes.h"

#include "common/bounds/table_key.h"
#include "server/jobs/mesh_codec.h"

namespace caustics::jobs {

Result<scene::Scene> load_slice_scene(store::Store& store, const SliceSpec& slice) {
    CAUSTICS_TRY(validate_slice(slice));
    std::vector<geometry::Mesh> meshes;
    meshes.reserve(slice.objects.size());
    for (const SliceObject& o : slice.objects) {
        CAUSTICS_TRY_ASSIGN(auto bytes, store.get_mesh(o.mesh_hash));
        if (!bytes)
            return fail(ErrorCode::not_found, "mesh " + o.mesh_hash.to_hex() +
                                                  " (object " + std::to_string(o.object_id) +
                                                  ") is not on the server: upload it");
        auto mesh = decode_canonical_mesh(*bytes);
        if (!mesh)
            return fail(mesh.error().code,
                        "stored mesh " + o.mesh_hash.to_hex() + ": " + mesh.error().message);
        meshes.push_back(std::move(*mesh));
    }
    return build_scene(slice, std::move(meshes));
}

std::string short_key(const table::TableKey& key) {
    return store::key_to_hex(key).substr(0, 8);
}

std::uint64_t bounded_triangles(const scene::Scene& scene, scene::Chain chain) {
    std::uint64_t total = 0;
    for (int o : bounds::specular_objects_for(scene, chain))
        total += scene.mesh_of(static_cast<std::size_t>(o)).usable_triangle_count();
    return total;
}

}  // namespace caustics::jobs
