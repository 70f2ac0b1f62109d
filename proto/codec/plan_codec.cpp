// SPDX-License-Identifier: Apache-2.0
#include "proto/codec/plan_codec.h"

#include <climits>
#include <cstring>
#include <set>
#include <type_traits>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include "common/util/check.h"

namespace caustics::codec {
namespace {

using google::protobuf::FieldDescriptor;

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

// The cpp type a parameter of C++ type T has in the message.
template <typename T>
constexpr FieldDescriptor::CppType cpp_type_of() {
    if constexpr (std::is_floating_point_v<T>)
        return FieldDescriptor::CPPTYPE_DOUBLE;
    else
        return FieldDescriptor::CPPTYPE_INT64;
}

// Returns the field `name` of BoundingParams with the cpp type of T, or nullptr.
template <typename T>
const FieldDescriptor* param_field(const char* name) {
    const FieldDescriptor* f = v1::BoundingParams::descriptor()->FindFieldByName(name);
    return f && f->cpp_type() == cpp_type_of<T>() ? f : nullptr;
}

template <typename Bytes>
Result<Bytes> bytes_of(const std::string& bytes, std::string_view field, const char* what) {
    Bytes out{};
    if (bytes.size() != out.size())
        return fail(ErrorCode::invalid_argument, std::string(field) + ": " + what +
                                                     " is 16 bytes, got " +
                                                     std::to_string(bytes.size()));
    std::memcpy(out.data(), bytes.data(), out.size());
    return out;
}

}  // namespace

std::string key_bytes(const table::TableKey& key) {
    return std::string(reinterpret_cast<const char*>(key.data()), key.size());
}

Result<table::TableKey> key_from_bytes(const std::string& bytes, std::string_view field) {
    return bytes_of<table::TableKey>(bytes, field, "a table key");
}

std::string mesh_hash_bytes(const scene::MeshHash& hash) {
    return std::string(reinterpret_cast<const char*>(hash.bytes.data()), hash.bytes.size());
}

Result<scene::MeshHash> mesh_hash_from_bytes(const std::string& bytes, std::string_view field) {
    CAUSTICS_TRY_ASSIGN(auto raw, (bytes_of<decltype(scene::MeshHash::bytes)>(
                                      bytes, field, "a mesh hash")));
    scene::MeshHash hash;
    hash.bytes = raw;
    return hash;
}

v1::Chain chain_to_proto(scene::Chain chain) {
    return static_cast<v1::Chain>(static_cast<int>(chain) + 1);
}

Result<scene::Chain> chain_from_proto(v1::Chain chain, std::string_view what) {
    const int v = static_cast<int>(chain);
    if (v < 1 || v > 6)
        return fail(ErrorCode::invalid_argument, std::string(what) +
                                                     ": chain: unspecified or unknown (" +
                                                     std::to_string(v) + ")");
    return static_cast<scene::Chain>(v - 1);
}

void params_to_proto(const bounds::BoundParams& params, v1::BoundingParams* out) {
    const auto* reflection = out->GetReflection();
    bounds::for_each_bound_param(params, [&](const bounds::BoundParamInfo& info, const auto& v) {
        using T = std::remove_cvref_t<decltype(v)>;
        const FieldDescriptor* f = param_field<T>(info.name);
        CAUSTICS_CHECK(f != nullptr);  // params_proto_mismatches() is empty (unit test)
        if constexpr (std::is_floating_point_v<T>)
            reflection->SetDouble(out, f, v);
        else
            reflection->SetInt64(out, f, static_cast<std::int64_t>(v));
    });
}

bounds::BoundParams params_from_proto(const v1::BoundingParams& in) {
    bounds::BoundParams params;
    const auto* reflection = in.GetReflection();
    bounds::for_each_bound_param(params, [&](const bounds::BoundParamInfo& info, auto& v) {
        using T = std::remove_cvref_t<decltype(v)>;
        const FieldDescriptor* f = param_field<T>(info.name);
        CAUSTICS_CHECK(f != nullptr);
        if constexpr (std::is_floating_point_v<T>)
            v = reflection->GetDouble(in, f);
        else
            v = static_cast<T>(reflection->GetInt64(in, f));
    });
    return params;
}

std::vector<std::string> params_proto_mismatches() {
    std::vector<std::string> out;
    std::set<std::string> names;
    const bounds::BoundParams params;
    bounds::for_each_bound_param(params, [&](const bounds::BoundParamInfo& info, const auto& v) {
        names.insert(info.name);
        if (!param_field<std::remove_cvref_t<decltype(v)>>(info.name))
            out.push_back(std::string(info.name) + ": not in BoundingParams with its type");
    });
    const auto* descriptor = v1::BoundingParams::descriptor();
    for (int k = 0; k < descriptor->field_count(); ++k)
        if (!names.count(descriptor->field(k)->name()))
            out.push_back(descriptor->field(k)->name() + ": not a bound parameter");
    return out;
}

void plan_to_proto(const bounds::TablePlan& p, v1::PrecomputeSpec* out) {
    out->Clear();
    out->set_chain(chain_to_proto(p.chain));
    out->set_light_index(p.light_index);
    set_vec(p.light_position, out->mutable_light_position());
    v1::ReceiverQuad* r = out->mutable_receiver();
    r->set_receiver_index(p.receiver.index);
    set_vec(p.receiver.quad.origin, r->mutable_origin());
    set_vec(p.receiver.quad.edge_u, r->mutable_edge_u());
    set_vec(p.receiver.quad.edge_v, r->mutable_edge_v());
    r->set_two_sided(p.receiver.two_sided);
    for (const bounds::PlanObject& o : p.objects) {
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
    out->set_grid_resolution(static_cast<std::uint32_t>(p.grid_resolution));
    params_to_proto(p.params, out->mutable_params());
}

Result<bounds::TablePlan> plan_from_proto(const v1::PrecomputeSpec& spec) {
    bounds::TablePlan p;
    CAUSTICS_TRY_ASSIGN(p.chain, chain_from_proto(spec.chain()));
    p.light_index = spec.light_index();
    if (!spec.has_light_position())
        return missing("light_position");
    p.light_position = vec_of(spec.light_position());
    if (!spec.has_receiver())
        return missing("receiver");
    const v1::ReceiverQuad& r = spec.receiver();
    if (!r.has_origin() || !r.has_edge_u() || !r.has_edge_v())
        return missing("receiver.origin/edge_u/edge_v");
    p.receiver.index = r.receiver_index();
    p.receiver.quad.origin = vec_of(r.origin());
    p.receiver.quad.edge_u = vec_of(r.edge_u());
    p.receiver.quad.edge_v = vec_of(r.edge_v());
    p.receiver.two_sided = r.two_sided();
    for (int k = 0; k < spec.objects_size(); ++k) {
        const v1::SpecularObject& o = spec.objects(k);
        const std::string field = "objects[" + std::to_string(k) + "]";
        bounds::PlanObject po;
        po.object_id = o.object_id();
        CAUSTICS_TRY_ASSIGN(po.mesh_hash, mesh_hash_from_bytes(o.mesh_hash(), "precompute spec: " +
                                                                                  field + ".mesh_hash"));
        po.two_sided = o.two_sided();
        if (o.material().has_conductor()) {
            const v1::Conductor& c = o.material().conductor();
            if (!c.has_eta() || !c.has_k())
                return missing(field + ".material.conductor.eta/k");
            po.material.type = scene::MaterialType::conductor;
            po.material.eta = vec_of(c.eta());
            po.material.k = vec_of(c.k());
        } else if (o.material().has_dielectric()) {
            po.material.type = scene::MaterialType::dielectric;
            po.material.ior = o.material().dielectric().ior();
        } else {
            return missing(field + ".material");
        }
        p.objects.push_back(po);
    }
    if (spec.grid_resolution() > static_cast<std::uint32_t>(INT_MAX))
        return fail(ErrorCode::invalid_argument, "precompute spec: grid_resolution: too large");
    p.grid_resolution = static_cast<int>(spec.grid_resolution());
    if (!spec.has_params())
        return missing("params");
    p.params = params_from_proto(spec.params());
    return p;
}

}  // namespace caustics::codec
