// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/plan_meshes.h"

#include "server/jobs/mesh_codec.h"

namespace caustics::jobs {

Result<std::vector<geometry::Mesh>> load_plan_meshes(store::Store& store,
                                                     const bounds::TablePlan& plan) {
    CAUSTICS_TRY(bounds::validate_plan(plan));
    CAUSTICS_TRY(bounds::check_computable(plan));  // never a job the bounder cannot run
    std::vector<geometry::Mesh> meshes;
    meshes.reserve(plan.objects.size());
    for (const bounds::PlanObject& o : plan.objects) {
        CAUSTICS_TRY_ASSIGN(auto bytes, store.get_mesh(o.mesh_hash));
        if (!bytes)
            return fail(ErrorCode::not_found, "mesh " + o.mesh_hash.to_hex() +
                                                  " (object " + std::to_string(o.object_id) +
                                                  ") is not on the server: upload it");
        auto mesh = decode_canonical_mesh(*bytes);
        if (!mesh)
            return fail(mesh.error().code,
                        "stored mesh " + o.mesh_hash.to_hex() + ": " + mesh.error().message);
        mesh->name = "mesh " + o.mesh_hash.to_hex();
        meshes.push_back(std::move(*mesh));
    }
    return meshes;
}

std::vector<const geometry::Mesh*> mesh_pointers(const std::vector<geometry::Mesh>& meshes) {
    std::vector<const geometry::Mesh*> out;
    out.reserve(meshes.size());
    for (const geometry::Mesh& m : meshes)
        out.push_back(&m);
    return out;
}

std::uint64_t bounded_triangles(const std::vector<geometry::Mesh>& meshes) {
    std::uint64_t total = 0;
    for (const geometry::Mesh& m : meshes)
        total += m.usable_triangle_count();
    return total;
}

}  // namespace caustics::jobs
