// SPDX-License-Identifier: Apache-2.0
#include "server/service/convert.h"

#include <algorithm>

namespace caustics::service {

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
