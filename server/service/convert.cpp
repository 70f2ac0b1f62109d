// SPDX-License-Identifier: Apache-2.0
#include "server/service/convert.h"

#include <climits>
#include <cstring>

namespace caustics::service {
namespace {

Vec3 vec_of(const v1::Vec3& v) { return Vec3(v.x(), v.y(), v.z()); }

void set_vec(const Vec3& v, v1::Vec3* out) {
    out->set_x(v.x);
    out->set_y(v.y);
    out->set_z(v.z);
}

tl::unexpected<Error> missing(std::string_view field) {
    return fail(ErrorCode::invalid_argument,
                "precompute spec: " + std::string(field) + ": required but not set");
}

}  // namespace

Result<table::TableKey> key_from_bytes(const std::string& bytes, std::string_view field) {
    table::TableKey key{};
    if (bytes.size() != key.size())
        return fail(ErrorCode::invalid_argument,
                    std::string(field) + ": a table key is 16 bytes, got " +
                        std::to_string(bytes.size()));
    std::memcpy(key.data(), bytes.data(), key.size());
    return key;
}

std::string key_bytes(const table::TableKey& key) {
    return std::string(reinterpret_cast<const char*>(key.data()), key.size());
}

Result<scene::MeshHash> mesh_hash_from_bytes(const std::string& bytes, std::string_view field) {
    scene::MeshHash hash;
    if (bytes.size() != hash.bytes.size())
        return fail(ErrorCode::invalid_argument,
                    std::string(field) + ": a mesh hash is 16 bytes, got " +
                        std::to_string(bytes.size()));
    std::memcpy(hash.bytes.data(), bytes.data(), hash.bytes.size());
    return hash;
}

std::string mesh_hash_bytes(const scene::MeshHash& hash) {
    return std::string(reinterpret_cast<const char*>(hash.bytes.data()), hash.bytes.size());
}

v1::Chain chain_to_proto(scene::Chain chain) {
    return static_cast<v1::Chain>(static_cast<int>(chain) + 1);
}

Result<scene::Chain> chain_from_proto(v1::Chain chain) {
    const int v = static_cast<int>(chain);
    if (v < 1 || v > 6)
        return fail(ErrorCode::invalid_argument,
                    "precompute spec: chain: unspecified or unknown (" + std::to_string(v) + ")");
    return static_cast<scene::Chain>(v - 1);
}

Result<jobs::SliceSpec> slice_from_proto(const v1::PrecomputeSpec& spec) {
    jobs::SliceSpec s;
    CAUSTICS_TRY_ASSIGN(s.chain, chain_from_proto(spec.chain()));
    s.light_index = spec.light_index();
    if (!spec.has_light_position())
        return missing("light_position");
    s.light_position = vec_of(spec.light_position());
    if (!spec.has_receiver())
        return missing("receiver");
    const v1::ReceiverQuad& r = spec.receiver();
    if (!r.has_origin() || !r.has_edge_u() || !r.has_edge_v())
        return missing("receiver.origin/edge_u/edge_v");
    s.receiver.index = r.receiver_index();
    s.receiver.quad.origin = vec_of(r.origin());
    s.receiver.quad.edge_u = vec_of(r.edge_u());
    s.receiver.quad.edge_v = vec_of(r.edge_v());
    s.receiver.two_sided = r.two_sided();
    for (int k = 0; k < spec.objects_size(); ++k) {
        const v1::SpecularObject& o = spec.objects(k);
        const std::string field = "precompute spec: objects[" + std::to_string(k) + "]";
        jobs::SliceObject so;
        so.object_id = o.object_id();
        CAUSTICS_TRY_ASSIGN(so.mesh_hash, mesh_hash_from_bytes(o.mesh_hash(), field + ".mesh_hash"));
        so.two_sided = o.two_sided();
        if (o.material().has_conductor()) {
            const v1::Conductor& c = o.material().conductor();
            if (!c.has_eta() || !c.has_k())
                return missing("objects[" + std::to_string(k) + "].material.conductor.eta/k");
            so.material.type = scene::MaterialType::conductor;
            so.material.eta = vec_of(c.eta());
            so.material.k = vec_of(c.k());
        } else if (o.material().has_dielectric()) {
            so.material.type = scene::MaterialType::dielectric;
            so.material.ior = o.material().dielectric().ior();
        } else {
            return missing("objects[" + std::to_string(k) + "].material");
        }
        s.objects.push_back(so);
    }
    if (spec.grid_resolution() > static_cast<std::uint32_t>(INT_MAX))
        return fail(ErrorCode::invalid_argument, "precompute spec: grid_resolution: too large");
    s.grid_resolution = static_cast<int>(spec.grid_resolution());
    if (!spec.has_params())
        return missing("params");
    const v1::BoundingParams& p = spec.params();
    s.params.alpha = p.alpha();
    s.params.sigma = p.sigma();
    s.params.min_box = p.min_box();
    s.params.tolerance = p.tolerance();
    s.params.sign_split_min_area = p.sign_split_min_area();
    s.params.min_irradiance_floor = p.min_irradiance_floor();
    s.params.max_nodes_per_triangle = static_cast<long>(p.max_nodes_per_triangle());
    return s;
}

void slice_to_proto(const jobs::SliceSpec& s, v1::PrecomputeSpec* out) {
    out->Clear();
    out->set_chain(chain_to_proto(s.chain));
    out->set_light_index(s.light_index);
    set_vec(s.light_position, out->mutable_light_position());
    v1::ReceiverQuad* r = out->mutable_receiver();
    r->set_receiver_index(s.receiver.index);
    set_vec(s.receiver.quad.origin, r->mutable_origin());
    set_vec(s.receiver.quad.edge_u, r->mutable_edge_u());
    set_vec(s.receiver.quad.edge_v, r->mutable_edge_v());
    r->set_two_sided(s.receiver.two_sided);
    for (const jobs::SliceObject& o : s.objects) {
        v1::SpecularObject* po = out->add_objects();
        po->set_object_id(o.object_id);
        po->set_mesh_hash(mesh_hash_bytes(o.mesh_hash));
        po->set_two_sided(o.two_sided);
        if (o.material.type == scene::MaterialType::conductor) {
            v1::Conductor* c = po->mutable_material()->mutable_conductor();
            set_vec(o.material.eta, c->mutable_eta());
            set_vec(o.material.k, c->mutable_k());
        } else {
            po->mutable_material()->mutable_dielectric()->set_ior(o.material.ior);
        }
    }
    out->set_grid_resolution(static_cast<std::uint32_t>(s.grid_resolution));
    v1::BoundingParams* p = out->mutable_params();
    p->set_alpha(s.params.alpha);
    p->set_sigma(s.params.sigma);
    p->set_min_box(s.params.min_box);
    p->set_tolerance(s.params.tolerance);
    p->set_sign_split_min_area(s.params.sign_split_min_area);
    p->set_min_irradiance_floor(s.params.min_irradiance_floor);
    p->set_max_nodes_per_triangle(s.params.max_nodes_per_triangle);
}

std::uint32_t band_count(std::uint64_t bytes) {
    return static_cast<std::uint32_t>(std::max<std::uint64_t>(1, (bytes + k_band_bytes - 1) / k_band_bytes));
}

void mesh_to_info(const store::MeshRecord& mesh, const std::vector<table::TableKey>& tables,
                  v1::MeshInfo* out) {
    out->set_mesh_hash(mesh_hash_bytes(mesh.hash));
    out->set_triangles(mesh.triangles);
    out->set_bytes(mesh.bytes);
    out->set_created_unix_ms(mesh.created_at * 1000);
    for (const table::TableKey& k : tables)
        out->add_table_keys(key_bytes(k));
}

void record_to_info(const store::TableRecord& r, v1::TableInfo* out) {
    out->set_table_key(key_bytes(r.key));
    out->set_state(v1::TABLE_STATE_COMPLETE);
    out->set_table_format_version(r.format_version);
    out->set_chain(chain_to_proto(r.chain));
    out->set_light_index(r.light);
    out->set_receiver_index(r.receiver);
    out->set_grid_resolution(r.res);
    out->set_entry_count(r.entries);
    out->set_serialized_bytes(r.payload_bytes);
    out->set_band_bytes(k_band_bytes);
    out->set_band_count(band_count(r.payload_bytes));
    out->set_checksum(r.checksum);
    for (const scene::MeshHash& h : r.mesh_hashes)
        out->add_mesh_hashes(mesh_hash_bytes(h));
    out->set_created_unix_ms(r.created_at * 1000);
    out->set_last_access_unix_ms(r.last_access * 1000);
    out->set_compute_ms(r.compute_seconds * 1000.0);
    out->set_parameters(r.params);
    out->set_producer(r.producer);
}

v1::JobState phase_to_proto(jobs::JobPhase phase) {
    switch (phase) {
    case jobs::JobPhase::queued: return v1::JOB_STATE_QUEUED;
    case jobs::JobPhase::running: return v1::JOB_STATE_RUNNING;
    case jobs::JobPhase::succeeded: return v1::JOB_STATE_SUCCEEDED;
    case jobs::JobPhase::failed: return v1::JOB_STATE_FAILED;
    case jobs::JobPhase::interrupted: return v1::JOB_STATE_INTERRUPTED;
    }
    return v1::JOB_STATE_UNSPECIFIED;
}

void status_to_progress(const jobs::JobStatus& s, v1::JobProgress* out) {
    out->set_job_id(s.id);
    out->set_table_key(key_bytes(s.key));
    out->set_state(phase_to_proto(s.phase));
    out->set_triangles_done(s.triangles_done);
    out->set_triangles_total(s.triangles_total);
    out->set_error_message(s.error);
    out->set_elapsed_ms(s.elapsed_ms);
    out->set_queue_position(s.queue_position);
    out->set_table_format_version(table::k_table_format_version);
}

}  // namespace caustics::service
