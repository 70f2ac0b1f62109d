// SPDX-License-Identifier: Apache-2.0
#include "client/net/proto_convert.h"

#include <algorithm>

namespace caustics::net {
namespace {

void set_vec(v1::Vec3* out, const Vec3& v) {
    out->set_x(v.x);
    out->set_y(v.y);
    out->set_z(v.z);
}

v1::Chain chain_to_proto(scene::Chain chain) {
    // caustics.v1.Chain numbers the canonical order from 1 (CHAIN_R = 1 ... CHAIN_TT = 6).
    return static_cast<v1::Chain>(static_cast<int>(chain) + 1);
}

template <typename Bytes>
std::string to_string_bytes(const Bytes& bytes) {
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

}  // namespace

std::string key_bytes(const table::TableKey& key) { return to_string_bytes(key); }

std::optional<table::TableKey> key_from_bytes(const std::string& bytes) {
    table::TableKey key{};
    if (bytes.size() != key.size())
        return std::nullopt;
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(key.data()));
    return key;
}

std::string hash_bytes(const scene::MeshHash& hash) { return to_string_bytes(hash.bytes); }

std::optional<scene::MeshHash> hash_from_bytes(const std::string& bytes) {
    scene::MeshHash hash;
    if (bytes.size() != hash.bytes.size())
        return std::nullopt;
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(hash.bytes.data()));
    return hash;
}

RemoteTableState state_from_proto(v1::TableState state) {
    switch (state) {
    case v1::TABLE_STATE_PENDING: return RemoteTableState::pending;
    case v1::TABLE_STATE_COMPLETE: return RemoteTableState::complete;
    case v1::TABLE_STATE_FAILED: return RemoteTableState::failed;
    default: return RemoteTableState::absent;
    }
}

ServerStats server_stats_from_proto(const v1::GetStatsResponse& reply) {
    ServerStats s;
    s.hits = reply.hits();
    s.misses = reply.misses();
    s.computed = reply.computed();
    s.bytes_served = reply.bytes_served();
    s.corrupt_entries = reply.corrupt_entries();
    s.tables = reply.tables();
    s.meshes = reply.meshes();
    s.table_bytes = reply.table_bytes();
    return s;
}

void to_proto(const TableRequest& request, v1::PrecomputeSpec* out) {
    out->set_chain(chain_to_proto(request.spec.chain));
    out->set_light_index(static_cast<std::uint32_t>(request.spec.light));
    set_vec(out->mutable_light_position(), request.light_position);
    v1::ReceiverQuad* receiver = out->mutable_receiver();
    receiver->set_receiver_index(static_cast<std::uint32_t>(request.spec.receiver));
    set_vec(receiver->mutable_origin(), request.receiver.origin);
    set_vec(receiver->mutable_edge_u(), request.receiver.edge_u);
    set_vec(receiver->mutable_edge_v(), request.receiver.edge_v);
    receiver->set_two_sided(request.receiver_two_sided);
    for (const SpecularObjectSpec& o : request.objects) {
        v1::SpecularObject* object = out->add_objects();
        object->set_object_id(static_cast<std::uint32_t>(o.object));
        object->set_mesh_hash(hash_bytes(o.mesh_hash));
        object->set_two_sided(o.two_sided);
        if (o.material == scene::MaterialType::dielectric) {
            object->mutable_material()->mutable_dielectric()->set_ior(o.ior);
        } else {
            v1::Conductor* conductor = object->mutable_material()->mutable_conductor();
            set_vec(conductor->mutable_eta(), o.eta);
            set_vec(conductor->mutable_k(), o.k);
        }
    }
    out->set_grid_resolution(static_cast<std::uint32_t>(request.grid_resolution));
    v1::BoundingParams* params = out->mutable_params();
    params->set_alpha(request.params.alpha);
    params->set_sigma(request.params.sigma);
    params->set_min_box(request.params.min_box);
    params->set_tolerance(request.params.tolerance);
    params->set_sign_split_min_area(request.params.sign_split_min_area);
    params->set_min_irradiance_floor(request.params.min_irradiance_floor);
    params->set_max_nodes_per_triangle(request.params.max_nodes_per_triangle);
}

std::string status_code_name(grpc::StatusCode code) {
    switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "status " + std::to_string(static_cast<int>(code));
    }
}

}  // namespace caustics::net
