// SPDX-License-Identifier: Apache-2.0
#include "tests/integration/server_fuzz_cases.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>

#include "common/table/table_io.h"
#include "server/service/convert.h"

namespace caustics::testing {
namespace {

using grpc::StatusCode;
using Codes = std::set<StatusCode>;

const std::string k_service = "/caustics.v1.CacheService/";
const std::vector<std::string> k_methods = {
    "UploadMesh",  "HasMeshes",  "RequestPrecompute", "WatchJob",     "GetTableInfo",
    "StreamTable", "ListTables", "ListMeshes",        "InspectTable", "GetStats",
    "VerifyTable", "EvictTables"};

std::uint64_t pick(FuzzRng& rng, std::uint64_t n) { return rng() % n; }

// Returns a length for a bytes field: mostly near the valid 16, sometimes empty or long.
std::size_t odd_length(FuzzRng& rng) {
    static const std::size_t lengths[] = {0, 1, 15, 16, 16, 16, 17, 32, 255, 4096};
    return lengths[pick(rng, std::size(lengths))];
}

// Returns a 16-byte key: random, all zero, all 0xff, or `known` with one bit flipped.
std::string odd_key(FuzzRng& rng, const std::string& known) {
    switch (pick(rng, 5)) {
    case 0: return std::string(16, '\0');
    case 1: return std::string(16, '\xff');
    case 2: {
        std::string k = known;
        k[pick(rng, k.size())] ^= static_cast<char>(1u << pick(rng, 8));
        return k;
    }
    case 3: return random_bytes(rng, odd_length(rng));
    default: return random_bytes(rng, 16);
    }
}

double odd_double(FuzzRng& rng) {
    static const double values[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::denorm_min(),
                                    -1.0,
                                    0.0,
                                    -0.0,
                                    1e300,
                                    -1e-300};
    if (pick(rng, 3) == 0)
        return std::uniform_real_distribution<double>(-10.0, 10.0)(rng);
    return values[pick(rng, std::size(values))];
}

std::uint64_t odd_count(FuzzRng& rng) {
    static const std::uint64_t values[] = {0, 1, 2, 7, 1u << 16, 1u << 31, ~0u,
                                           std::uint64_t{1} << 40, ~std::uint64_t{0}};
    return values[pick(rng, std::size(values))];
}

// Applies one random mutation to `spec`. Values that would make a valid but costly job
// (fine grids, tiny boxes) are not drawn: CI time is bounded (issue 14).
std::string mutate_spec(FuzzRng& rng, v1::PrecomputeSpec& spec) {
    auto vec = [&](v1::Vec3* v) {
        const double d = odd_double(rng);
        const std::uint64_t axis = pick(rng, 3);
        if (axis == 0)
            v->set_x(d);
        else if (axis == 1)
            v->set_y(d);
        else
            v->set_z(d);
        char text[40];
        std::snprintf(text, sizeof(text), ".%c=%g", static_cast<char>('x' + axis), d);
        return std::string(text);
    };
    switch (pick(rng, 16)) {
    case 0: spec.set_chain(static_cast<v1::Chain>(pick(rng, 9))); return "chain";
    case 1: spec.set_light_index(static_cast<std::uint32_t>(odd_count(rng))); return "light";
    case 2: return "light_position" + vec(spec.mutable_light_position());
    case 3: return "receiver.origin" + vec(spec.mutable_receiver()->mutable_origin());
    case 4: return "receiver.edge_u" + vec(spec.mutable_receiver()->mutable_edge_u());
    case 5:
        spec.mutable_receiver()->set_receiver_index(static_cast<std::uint32_t>(pick(rng, 4)));
        return "receiver.index";
    case 6: spec.clear_receiver(); return "no receiver";
    case 7: {
        static const std::uint32_t res[] = {0, 1, 3, 1u << 20, ~0u};
        spec.set_grid_resolution(res[pick(rng, std::size(res))]);
        return "grid_resolution";
    }
    case 8: spec.mutable_params()->set_min_box(pick(rng, 2) ? -1.0 : 2.0); return "min_box";
    case 9: spec.mutable_params()->set_alpha(odd_double(rng)); return "alpha";
    case 10: spec.mutable_params()->set_tolerance(odd_double(rng)); return "tolerance";
    case 11:
        spec.mutable_params()->set_max_nodes_per_triangle(-static_cast<std::int64_t>(
            pick(rng, 3)));
        return "max_nodes";
    case 12: {
        const int n = static_cast<int>(pick(rng, 3) == 0 ? 5000 : 1 + pick(rng, 3));
        for (int k = 0; k < n; ++k)
            *spec.add_objects() = spec.objects(0);
        return "objects x" + std::to_string(n);
    }
    case 13: spec.mutable_objects(0)->set_mesh_hash(random_bytes(rng, odd_length(rng)));
        return "mesh_hash";
    case 14: spec.mutable_objects(0)->set_object_id(static_cast<std::uint32_t>(odd_count(rng)));
        return "object_id";
    default:
        spec.mutable_objects(0)->mutable_material()->mutable_dielectric()->set_ior(
            odd_double(rng));
        return "material";
    }
}

// Judges `status` against the codes the case allows; OK answers are checked by `check`.
FuzzVerdict judge(std::string name, const grpc::Status& status, const Codes& allowed,
                  const std::function<std::string()>& check = {}) {
    FuzzVerdict v{std::move(name), status, {}};
    if (status.error_code() == StatusCode::UNKNOWN)
        v.problem = "UNKNOWN (a handler threw?)";
    else if (!allowed.count(status.error_code()))
        v.problem = "status " + std::to_string(status.error_code()) + " not allowed";
    else if (!status.ok() && status.error_message().empty())
        v.problem = "failure without a message";
    else if (status.ok() && check)
        v.problem = check();
    return v;
}

const Codes k_lookup = {StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::NOT_FOUND};
const Codes k_too_big = {StatusCode::INVALID_ARGUMENT, StatusCode::RESOURCE_EXHAUSTED};

FuzzVerdict upload_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    std::vector<v1::UploadMeshRequest> msgs(1 + pick(rng, 3));
    std::string name = "UploadMesh";
    const int variant = static_cast<int>(pick(rng, 4));
    if (variant == 0) {  // the real mesh with flipped bytes under its own hash
        std::string data(w.mesh.begin(), w.mesh.end());
        data[pick(rng, data.size())] ^= static_cast<char>(1 + pick(rng, 255));
        msgs.resize(1);
        msgs[0].set_mesh_hash(random_bytes(rng, 16));  // an unknown hash: bytes are read
        msgs[0].set_total_bytes(data.size());
        msgs[0].set_triangle_count((data.size() - 24) / 144);
        msgs[0].set_data(data);
        name += " corrupt bytes";
    } else {
        msgs[0].set_mesh_hash(variant == 1 ? w.mesh_hash : random_bytes(rng, odd_length(rng)));
        msgs[0].set_total_bytes(pick(rng, 2) ? odd_count(rng) : 24 + 144 * pick(rng, 4));
        msgs[0].set_triangle_count(pick(rng, 2) ? odd_count(rng) : pick(rng, 4));
        for (auto& m : msgs)
            m.set_data(random_bytes(rng, pick(rng, 3) == 0 ? 0 : pick(rng, 600)));
        if (variant == 3)  // one message over the server's receive limit
            msgs.back().set_data(std::string(w.max_message_bytes + 1, 'x'));
        name += " random header x" + std::to_string(msgs.size());
    }
    const bool cancel = pick(rng, 4) == 0;
    v1::UploadMeshResponse resp;
    auto ctx = context(30.0);
    auto writer = stub.UploadMesh(ctx.get(), &resp);
    for (const auto& m : msgs)
        if (!writer->Write(m))
            break;
    if (cancel)
        ctx->TryCancel();  // truncated mid-stream
    else
        writer->WritesDone();
    const grpc::Status st = writer->Finish();
    Codes allowed = {StatusCode::INVALID_ARGUMENT, StatusCode::RESOURCE_EXHAUSTED};
    if (cancel)
        allowed.insert(StatusCode::CANCELLED);
    if (variant == 1)  // the server has this hash: it may end the call at once
        allowed.insert(StatusCode::OK);
    return judge(name + (cancel ? " cancelled" : ""), st, allowed, [&]() -> std::string {
        return resp.already_present() ? "" : "an upload of garbage was stored";
    });
}

FuzzVerdict has_meshes_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    v1::HasMeshesRequest req;
    const std::size_t n = pick(rng, 5) == 0 ? 65536 + pick(rng, 2) : pick(rng, 40);
    const bool odd = pick(rng, 2) == 0;
    for (std::size_t k = 0; k < n; ++k)
        req.add_mesh_hashes(k == 0 ? w.mesh_hash
                                   : random_bytes(rng, odd && k == n - 1 ? odd_length(rng) : 16));
    v1::HasMeshesResponse resp;
    auto ctx = context(30.0);
    const grpc::Status st = stub.HasMeshes(ctx.get(), req, &resp);
    return judge("HasMeshes x" + std::to_string(n), st,
                 {StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::RESOURCE_EXHAUSTED},
                 [&]() -> std::string {
                     if (resp.missing_size() > req.mesh_hashes_size())
                         return "more missing than asked";
                     return "";
                 });
}

FuzzVerdict precompute_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    v1::RequestPrecomputeRequest req;
    *req.mutable_spec() = w.spec;
    std::string name = "RequestPrecompute";
    const int mutations = static_cast<int>(pick(rng, 4));
    for (int k = 0; k < mutations; ++k)
        name += " " + mutate_spec(rng, *req.mutable_spec());
    const int expect = static_cast<int>(pick(rng, 3));
    if (expect == 1)
        req.set_expected_table_key(w.key);
    if (expect == 2)
        req.set_expected_table_key(odd_key(rng, w.key));
    if (pick(rng, 8) == 0) {
        req.clear_spec();
        name += " no spec";
    }
    v1::RequestPrecomputeResponse resp;
    auto ctx = context(30.0);
    const grpc::Status st = stub.RequestPrecompute(ctx.get(), req, &resp);
    return judge(name, st,
                 {StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::NOT_FOUND,
                  StatusCode::RESOURCE_EXHAUSTED},
                 [&]() -> std::string {
                     if (resp.table_key().size() != 16)
                         return "OK without a 16-byte key";
                     if (mutations == 0 && req.has_spec() && resp.table_key() != w.key)
                         return "the unmutated spec got another key";
                     if (expect == 2 && !req.expected_table_key().empty() &&
                         resp.table_key() != req.expected_table_key())
                         return "OK although the expected key differs";
                     return "";
                 });
}

FuzzVerdict watch_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    v1::WatchJobRequest req;
    switch (pick(rng, 4)) {
    case 0: req.set_job_id(odd_count(rng)); break;
    case 1: req.set_table_key(odd_key(rng, w.key)); break;
    case 2: req.set_table_key(w.key); break;
    default: break;  // neither
    }
    const bool cancel = pick(rng, 3) == 0;
    auto ctx = context(30.0);
    auto reader = stub.WatchJob(ctx.get(), req);
    v1::JobProgress p;
    int n = 0;
    while (reader->Read(&p)) {
        if (++n == 1 && cancel)
            ctx->TryCancel();
    }
    const grpc::Status st = reader->Finish();
    Codes allowed = k_lookup;
    if (cancel)
        allowed.insert(StatusCode::CANCELLED);
    return judge("WatchJob", st, allowed);
}

// True when `got` decodes to the reference table up to the light and receiver indices
// of its header: those are labels outside the key (the key hashes the light's position
// and the receiver's quad), so a request that only renumbers them shares the table, and
// the client adopts it under its own indices (net::adopt_table).
bool same_table_up_to_labels(const std::vector<std::uint8_t>& got,
                             const std::vector<std::uint8_t>& reference) {
    auto a = table::deserialize(got);
    auto b = table::deserialize(reference);
    if (!a || !b)
        return false;
    table::TableHeader ha = a->header();
    ha.light = b->header().light;
    ha.receiver = b->header().receiver;
    const auto same = [](auto x, auto y) { return std::equal(x.begin(), x.end(), y.begin(), y.end()); };
    return ha == b->header() && same(a->cell_offsets(), b->cell_offsets()) &&
           same(a->tuples(), b->tuples()) && same(a->tuples2(), b->tuples2()) &&
           same(a->bounds(), b->bounds());
}

FuzzVerdict stream_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    v1::StreamTableRequest req;
    const bool known = pick(rng, 2) == 0;
    req.set_table_key(known ? w.key : odd_key(rng, w.key));
    static const std::uint32_t bands[] = {0, 0, 1, 2, 1000, ~0u};
    req.set_first_band(bands[pick(rng, std::size(bands))]);
    req.set_inspect(pick(rng, 2) == 0);
    const int cancel_after = pick(rng, 3) == 0 ? 1 : -1;
    auto ctx = context(30.0);
    auto reader = stub.StreamTable(ctx.get(), req);
    v1::TableBand band;
    std::vector<std::uint8_t> bytes;
    int n = 0;
    while (reader->Read(&band)) {
        bytes.insert(bytes.end(), band.data().begin(), band.data().end());
        if (++n == cancel_after)
            ctx->TryCancel();
    }
    const grpc::Status st = reader->Finish();
    Codes allowed = {StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::NOT_FOUND,
                     StatusCode::OUT_OF_RANGE};
    if (cancel_after > 0)
        allowed.insert(StatusCode::CANCELLED);
    return judge("StreamTable first_band " + std::to_string(req.first_band()), st, allowed,
                 [&]() -> std::string {
                     if (!known)
                         return "a table for a key nobody made";
                     const std::size_t from =
                         std::size_t{req.first_band()} * service::k_band_bytes;
                     if (from == 0 && same_table_up_to_labels(bytes, w.table))
                         return "";
                     if (from > w.table.size() || bytes.size() != w.table.size() - from ||
                         !std::equal(bytes.begin(), bytes.end(), w.table.begin() + from))
                         return "streamed bytes differ from the reference table";
                     return "";
                 });
}

FuzzVerdict lookup_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    auto ctx = context(30.0);
    switch (pick(rng, 5)) {
    case 0: {
        v1::GetTableInfoRequest req;
        req.set_table_key(odd_key(rng, w.key));
        v1::TableInfo resp;
        return judge("GetTableInfo", stub.GetTableInfo(ctx.get(), req, &resp), k_lookup);
    }
    case 1: {
        v1::InspectTableRequest req;
        req.set_table_key(pick(rng, 2) ? w.key : odd_key(rng, w.key));
        v1::InspectTableResponse resp;
        return judge("InspectTable", stub.InspectTable(ctx.get(), req, &resp), k_lookup);
    }
    case 2: {
        v1::VerifyTableRequest req;
        if (pick(rng, 2))
            req.set_table_key(pick(rng, 2) ? w.key : odd_key(rng, w.key));
        req.set_evict_corrupt(pick(rng, 2) == 0);
        v1::VerifyTableResponse resp;
        return judge("VerifyTable", stub.VerifyTable(ctx.get(), req, &resp), k_lookup,
                     [&]() -> std::string {
                         return resp.failed() == 0 ? "" : "verify found a corrupt table";
                     });
    }
    case 3: {
        v1::ListTablesRequest req;
        if (pick(rng, 2))
            req.set_mesh_hash(pick(rng, 2) ? w.mesh_hash : random_bytes(rng, odd_length(rng)));
        req.set_limit(static_cast<std::uint32_t>(odd_count(rng)));
        v1::ListTablesResponse resp;
        return judge("ListTables", stub.ListTables(ctx.get(), req, &resp), k_lookup);
    }
    default: {
        v1::ListMeshesResponse meshes;
        return judge("ListMeshes", stub.ListMeshes(ctx.get(), {}, &meshes), {StatusCode::OK});
    }
    }
}

FuzzVerdict evict_case(Stub& stub, const FuzzWorld& w, FuzzRng& rng) {
    v1::EvictTablesRequest req;
    const std::size_t n = pick(rng, 6) == 0 ? 20000 : pick(rng, 4);
    for (std::size_t k = 0; k < n; ++k)
        req.add_table_keys(pick(rng, 4) == 0 ? w.key : odd_key(rng, w.key));
    if (pick(rng, 2)) {
        static const std::int64_t ages[] = {-1, 1, 3600, std::numeric_limits<std::int64_t>::max(),
                                            std::numeric_limits<std::int64_t>::min()};
        req.set_older_than_seconds(ages[pick(rng, std::size(ages))]);
    }
    req.set_dry_run(pick(rng, 3) != 0);  // mostly dry: the reference table is wanted
    v1::EvictTablesResponse resp;
    auto ctx = context(30.0);
    return judge("EvictTables x" + std::to_string(n) + " older_than " +
                     std::to_string(req.older_than_seconds()),
                 stub.EvictTables(ctx.get(), req, &resp),
                 {StatusCode::OK, StatusCode::INVALID_ARGUMENT,
                  StatusCode::RESOURCE_EXHAUSTED});
}

// Returns true when `messages` is one request `method` can decode (UploadMesh: any
// number of them).
bool decodable(const std::string& method, const std::vector<std::string>& messages) {
    static const std::map<std::string, std::function<std::unique_ptr<google::protobuf::Message>()>>
        k_requests = {
            {"UploadMesh", [] { return std::make_unique<v1::UploadMeshRequest>(); }},
            {"HasMeshes", [] { return std::make_unique<v1::HasMeshesRequest>(); }},
            {"RequestPrecompute", [] { return std::make_unique<v1::RequestPrecomputeRequest>(); }},
            {"WatchJob", [] { return std::make_unique<v1::WatchJobRequest>(); }},
            {"GetTableInfo", [] { return std::make_unique<v1::GetTableInfoRequest>(); }},
            {"StreamTable", [] { return std::make_unique<v1::StreamTableRequest>(); }},
            {"ListTables", [] { return std::make_unique<v1::ListTablesRequest>(); }},
            {"ListMeshes", [] { return std::make_unique<v1::ListMeshesRequest>(); }},
            {"InspectTable", [] { return std::make_unique<v1::InspectTableRequest>(); }},
            {"GetStats", [] { return std::make_unique<v1::GetStatsRequest>(); }},
            {"VerifyTable", [] { return std::make_unique<v1::VerifyTableRequest>(); }},
            {"EvictTables", [] { return std::make_unique<v1::EvictTablesRequest>(); }}};
    if (method != "UploadMesh" && messages.size() != 1)
        return false;
    for (const std::string& m : messages)
        if (!k_requests.at(method)()->ParseFromString(m))
            return false;
    return true;
}

// Raw bytes where a message belongs: random garbage, a valid message of another RPC, a
// truncated valid spec; sometimes two messages on a unary RPC or a truncated stream.
FuzzVerdict raw_case(grpc::GenericStub& generic, const FuzzWorld& w, FuzzRng& rng) {
    const std::string method = k_methods[pick(rng, k_methods.size())];
    std::string body;
    switch (pick(rng, 3)) {
    case 0: body = random_bytes(rng, pick(rng, 2) ? pick(rng, 64) : pick(rng, 70000)); break;
    case 1: {
        v1::RequestPrecomputeRequest req;
        *req.mutable_spec() = w.spec;
        body = req.SerializeAsString();
        body.resize(pick(rng, body.size() + 1));
        break;
    }
    default: {
        v1::StreamTableRequest req;
        req.set_table_key(w.key);
        body = req.SerializeAsString();
        break;
    }
    }
    std::vector<std::string> messages = {body};
    if (pick(rng, 4) == 0)
        messages.push_back(random_bytes(rng, 8));
    const int cancel = pick(rng, 5) == 0 ? 0 : -1;
    const grpc::Status st = raw_call(generic, k_service + method, messages, cancel);
    const std::string name = "raw " + method + " " + std::to_string(body.size()) + " bytes x" +
                             std::to_string(messages.size());
    // gRPC itself answers a request it cannot decode (bytes that do not parse as the
    // method's request) with INTERNAL and no message, before any handler runs; a
    // handler's own INTERNAL always has a message. A second message on a unary call
    // sometimes leaves gRPC 1.51's call open until the deadline (raw_call: 5 s).
    const bool gone_by_grpc =
        (st.error_code() == StatusCode::INTERNAL && st.error_message().empty()) ||
        st.error_code() == StatusCode::DEADLINE_EXCEEDED;
    if (gone_by_grpc && !decodable(method, messages))
        return FuzzVerdict{name, st, {}};
    return judge(name, st,
                 {StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::NOT_FOUND,
                  StatusCode::OUT_OF_RANGE, StatusCode::RESOURCE_EXHAUSTED,
                  StatusCode::CANCELLED});
}

}  // namespace

std::string random_bytes(FuzzRng& rng, std::size_t n) {
    std::string s(n, '\0');
    for (auto& c : s)
        c = static_cast<char>(rng());
    return s;
}

grpc::Status raw_call(grpc::GenericStub& generic, const std::string& method,
                      const std::vector<std::string>& messages, int cancel_after_reads) {
    grpc::CompletionQueue cq;
    auto ctx = context(5.0);
    auto call = generic.PrepareCall(ctx.get(), method, &cq);
    void* tag = nullptr;
    bool ok = false;
    // One operation at a time: start it, then take its completion.
    auto step = [&](auto&& start) {
        start();
        return cq.Next(&tag, &ok) && ok;
    };
    bool alive = step([&] { call->StartCall(nullptr); });
    for (const auto& m : messages) {
        if (!alive)
            break;
        grpc::Slice slice(m);
        grpc::ByteBuffer buffer(&slice, 1);
        alive = step([&] { call->Write(buffer, nullptr); });
    }
    if (cancel_after_reads == 0)
        ctx->TryCancel();
    else if (alive)
        alive = step([&] { call->WritesDone(nullptr); });
    for (int reads = 0; alive && cancel_after_reads != 0; ++reads) {
        if (reads == cancel_after_reads) {
            ctx->TryCancel();
            break;
        }
        grpc::ByteBuffer in;
        alive = step([&] { call->Read(&in, nullptr); });
    }
    grpc::Status status;
    call->Finish(&status, nullptr);
    cq.Next(&tag, &ok);
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
    return status;
}

FuzzVerdict run_fuzz_case(Stub& stub, grpc::GenericStub& generic, const FuzzWorld& world,
                          FuzzRng& rng) {
    switch (pick(rng, 9)) {
    case 0: return upload_case(stub, world, rng);
    case 1: return has_meshes_case(stub, world, rng);
    case 2:
    case 3: return precompute_case(stub, world, rng);
    case 4: return watch_case(stub, world, rng);
    case 5: return stream_case(stub, world, rng);
    case 6: return lookup_case(stub, world, rng);
    case 7: return evict_case(stub, world, rng);
    default: return raw_case(generic, world, rng);
    }
}

}  // namespace caustics::testing
