// SPDX-License-Identifier: Apache-2.0
// Malformed requests get a clear status (never UNKNOWN) and the server keeps serving:
// bad ids, NaN, huge sizes, wrong hashes, truncated uploads, unknown keys, oversized
// messages, missing token; plus the health and reflection services.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <grpcpp/generic/generic_stub.h>

#include "client/net/grpc_channel.h"
#include "common/scene/mesh_hash.h"
#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using grpc::StatusCode;
using scene::Chain;

class ServerErrors : public ::testing::Test {
  protected:
    ServerErrors()
        : m_server(m_dir.path() / "cache.db", {}, host_options()),
          m_scene(load_scene_json(mirror_scene_json("plane_low.obj", 16, 1e-2))) {}

    static service::HostOptions host_options() {
        service::HostOptions o;
        o.max_mesh_bytes = 1 << 20;  // 7000 triangles
        o.max_message_bytes = 256 << 10;
        return o;
    }

    grpc::Status request_spec(const v1::PrecomputeSpec& spec) {
        v1::RequestPrecomputeResponse resp;
        return request(*m_stub, spec, &resp);
    }

    // Uploads raw messages (each as given) and returns the final status.
    grpc::Status upload_raw(const std::vector<v1::UploadMeshRequest>& messages) {
        v1::UploadMeshResponse resp;
        auto ctx = context();
        auto writer = m_stub->UploadMesh(ctx.get(), &resp);
        for (const auto& m : messages)
            if (!writer->Write(m))
                break;
        writer->WritesDone();
        return writer->Finish();
    }

    // After every bad request: the server still answers and computes correctly.
    void expect_still_serving() {
        EXPECT_TRUE(stats(*m_stub).IsInitialized());
        upload_missing(*m_stub, m_scene, Chain::R);
        v1::RequestPrecomputeResponse resp;
        const grpc::Status s = request(*m_stub, spec_of(m_scene, Chain::R), &resp);
        EXPECT_TRUE(s.ok()) << s.error_message();
    }

    TempDir m_dir;
    InProcessServer m_server;
    std::unique_ptr<Stub> m_stub = m_server.stub();
    scene::Scene m_scene;
};

TEST_F(ServerErrors, BadSpecsAreInvalidArgument) {
    upload_missing(*m_stub, m_scene, Chain::R);
    const v1::PrecomputeSpec good = spec_of(m_scene, Chain::R);
    std::vector<std::pair<std::string, v1::PrecomputeSpec>> cases;
    auto add = [&](std::string name, auto edit) {
        v1::PrecomputeSpec s = good;
        edit(s);
        cases.emplace_back(std::move(name), s);
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    add("NaN light", [&](auto& s) { s.mutable_light_position()->set_x(nan); });
    // Finite but huge: overflowed the bounder, whose check stopped the server (issue 14,
    // server_fuzz_test); one limit with the scene parser (coordinate_limit.h).
    add("light at 1e300", [&](auto& s) { s.mutable_light_position()->set_x(1e300); });
    add("receiver at -1e10", [&](auto& s) { s.mutable_receiver()->mutable_origin()->set_z(-1e10); });
    add("huge receiver edge", [&](auto& s) {
        s.mutable_receiver()->mutable_edge_u()->set_x(std::numeric_limits<double>::max());
    });
    add("inf receiver", [&](auto& s) {
        s.mutable_receiver()->mutable_edge_u()->set_y(std::numeric_limits<double>::infinity());
    });
    add("zero-area receiver", [&](auto& s) { s.mutable_receiver()->mutable_edge_v()->set_y(0); });
    add("no chain", [&](auto& s) { s.set_chain(v1::CHAIN_UNSPECIFIED); });
    add("two-bounce chain", [&](auto& s) { s.set_chain(v1::CHAIN_RR); });
    add("T chain on a conductor", [&](auto& s) { s.set_chain(v1::CHAIN_T); });
    add("no objects", [&](auto& s) { s.clear_objects(); });
    add("duplicate object id", [&](auto& s) { *s.add_objects() = s.objects(0); });
    add("object id out of range", [&](auto& s) { s.mutable_objects(0)->set_object_id(1u << 20); });
    add("light index out of range", [&](auto& s) { s.set_light_index(1u << 30); });
    add("short mesh hash", [&](auto& s) { s.mutable_objects(0)->set_mesh_hash("abc"); });
    add("no material", [&](auto& s) { s.mutable_objects(0)->clear_material(); });
    add("negative eta", [&](auto& s) {
        s.mutable_objects(0)->mutable_material()->mutable_conductor()->mutable_eta()->set_x(-1);
    });
    add("huge grid", [&](auto& s) { s.set_grid_resolution(1u << 20); });
    add("zero grid", [&](auto& s) { s.set_grid_resolution(0); });
    add("NaN alpha", [&](auto& s) { s.mutable_params()->set_alpha(nan); });
    add("alpha 1", [&](auto& s) { s.mutable_params()->set_alpha(1.0); });
    add("zero node cap", [&](auto& s) { s.mutable_params()->set_max_nodes_per_triangle(0); });
    add("no params", [&](auto& s) { s.clear_params(); });
    add("no receiver", [&](auto& s) { s.clear_receiver(); });
    for (const auto& [name, spec] : cases) {
        const grpc::Status st = request_spec(spec);
        EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT) << name << ": " << st.error_message();
        EXPECT_FALSE(st.error_message().empty()) << name;
    }
    // A wrong expected key is refused with the server's key description.
    v1::RequestPrecomputeRequest req;
    *req.mutable_spec() = good;
    req.set_expected_table_key(std::string(16, 'x'));
    v1::RequestPrecomputeResponse resp;
    auto ctx = context();
    const grpc::Status st = m_stub->RequestPrecompute(ctx.get(), req, &resp);
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("grid_resolution=16"), std::string::npos);
    const v1::GetStatsResponse s = stats(*m_stub);
    EXPECT_EQ(s.misses() + s.hits(), 0u);  // refused requests count nothing
    expect_still_serving();
}

// A two-bounce plan (valid: RR over the conductor) is refused with the reason (issue 12: no
// pair bounder yet), with its mesh missing or uploaded, no job runs, and the server keeps
// serving.
TEST_F(ServerErrors, TwoBounceSpecIsRefusedAsNotComputedYet) {
    v1::PrecomputeSpec spec = spec_of(m_scene, Chain::R);
    spec.set_chain(v1::CHAIN_RR);
    for (const bool uploaded : {false, true}) {
        if (uploaded)
            upload_missing(*m_stub, m_scene, Chain::R);
        const grpc::Status st = request_spec(spec);
        EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT) << st.error_message();
        EXPECT_NE(st.error_message().find("RR: two-bounce tables are not computed yet"),
                  std::string::npos)
            << uploaded << ": " << st.error_message();
    }
    const v1::GetStatsResponse s = stats(*m_stub);
    EXPECT_EQ(s.misses() + s.hits(), 0u);  // refused: nothing queued or counted
    expect_still_serving();
}

TEST_F(ServerErrors, UnknownMeshIsNotFound) {
    v1::PrecomputeSpec spec = spec_of(m_scene, Chain::R);  // mesh not uploaded
    const grpc::Status st = request_spec(spec);
    EXPECT_EQ(st.error_code(), StatusCode::NOT_FOUND) << st.error_message();
    EXPECT_NE(st.error_message().find(scene::hash_mesh(m_scene.meshes[0]).to_hex()),
              std::string::npos);
    expect_still_serving();
}

TEST_F(ServerErrors, BadUploads) {
    const geometry::Mesh& mesh = m_scene.meshes[0];
    const std::vector<std::uint8_t> bytes = scene::canonical_mesh_bytes(mesh);
    const std::string hash = service::mesh_hash_bytes(scene::hash_mesh(mesh));
    auto first = [&](std::uint64_t total, std::uint64_t triangles, std::size_t data) {
        v1::UploadMeshRequest m;
        m.set_mesh_hash(hash);
        m.set_total_bytes(total);
        m.set_triangle_count(triangles);
        m.set_data(reinterpret_cast<const char*>(bytes.data()), std::min(data, bytes.size()));
        return m;
    };
    const std::uint64_t n = mesh.triangle_count();
    EXPECT_EQ(upload_raw({}).error_code(), StatusCode::INVALID_ARGUMENT);  // empty stream
    // Declared size over --max-mesh-bytes.
    const std::uint64_t huge = 1'000'000'000;
    EXPECT_EQ(upload_raw({first(24 + 144 * huge, huge, 0)}).error_code(),
              StatusCode::RESOURCE_EXHAUSTED);
    // Size and count disagree; absurd counts that overflow 144 * count.
    EXPECT_EQ(upload_raw({first(bytes.size(), n + 1, bytes.size())}).error_code(),
              StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(upload_raw({first(bytes.size(), ~0ull / 100, 0)}).error_code(),
              StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(upload_raw({first(10, 0, 0)}).error_code(), StatusCode::INVALID_ARGUMENT);
    // Truncated: the stream ends early.
    grpc::Status st = upload_raw({first(bytes.size(), n, bytes.size() / 2)});
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("truncated"), std::string::npos) << st.error_message();
    // More data than declared.
    v1::UploadMeshRequest extra;
    extra.set_data("0123456789");
    EXPECT_EQ(upload_raw({first(bytes.size(), n, bytes.size()), extra}).error_code(),
              StatusCode::INVALID_ARGUMENT);
    // A hash that does not match the bytes.
    v1::UploadMeshRequest wrong = first(bytes.size(), n, bytes.size());
    wrong.set_mesh_hash(std::string(16, '\x01'));
    EXPECT_EQ(upload_raw({wrong}).error_code(), StatusCode::INVALID_ARGUMENT);
    // NaN coordinates with a correct hash of those bytes.
    geometry::Mesh bad = mesh;
    bad.positions[0].x = std::numeric_limits<double>::quiet_NaN();
    st = upload_mesh(*m_stub, bad);
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("not finite"), std::string::npos) << st.error_message();
    // Finite coordinates beyond the scene coordinate limit, with a correct hash.
    geometry::Mesh far = mesh;
    far.positions[0].x = 1e300;
    st = upload_mesh(*m_stub, far);
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("beyond the coordinate limit"), std::string::npos)
        << st.error_message();
    // Non-unit normals.
    geometry::Mesh skew = mesh;
    skew.corner_normals[0][0] = Vec3(0.0, 0.0, 2.0);
    EXPECT_EQ(upload_mesh(*m_stub, skew).error_code(), StatusCode::INVALID_ARGUMENT);
    // One message over --max-message-bytes (gRPC's own limit).
    v1::UploadMeshRequest big = first(bytes.size(), n, 0);
    big.set_data(std::string(512 << 10, 'x'));
    EXPECT_EQ(upload_raw({big}).error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(stats(*m_stub).meshes(), 0u);  // nothing stored
    // The real upload, in small chunks, works and is idempotent.
    v1::UploadMeshResponse resp;
    ASSERT_TRUE(upload_mesh(*m_stub, mesh, 100, &resp).ok());
    EXPECT_FALSE(resp.already_present());
    EXPECT_EQ(resp.bytes_received(), bytes.size());
    ASSERT_TRUE(upload_mesh(*m_stub, mesh, 100, &resp).ok());
    EXPECT_TRUE(resp.already_present());
    EXPECT_EQ(stats(*m_stub).meshes(), 1u);
    expect_still_serving();
}

TEST_F(ServerErrors, UnknownKeys) {
    const std::string key(16, '\x7f');
    std::vector<std::uint8_t> bytes;
    EXPECT_EQ(fetch(*m_stub, key, &bytes).error_code(), StatusCode::NOT_FOUND);
    EXPECT_EQ(fetch(*m_stub, "short", &bytes).error_code(), StatusCode::INVALID_ARGUMENT);
    v1::GetTableInfoRequest info_req;
    info_req.set_table_key(key);
    v1::TableInfo info;
    auto ctx = context();
    ASSERT_TRUE(m_stub->GetTableInfo(ctx.get(), info_req, &info).ok());
    EXPECT_EQ(info.state(), v1::TABLE_STATE_ABSENT);
    v1::InspectTableRequest inspect_req;
    inspect_req.set_table_key(key);
    v1::InspectTableResponse inspect;
    ctx = context();
    EXPECT_EQ(m_stub->InspectTable(ctx.get(), inspect_req, &inspect).error_code(),
              StatusCode::NOT_FOUND);
    v1::VerifyTableRequest verify_req;
    verify_req.set_table_key(key);
    v1::VerifyTableResponse verify;
    ctx = context();
    EXPECT_EQ(m_stub->VerifyTable(ctx.get(), verify_req, &verify).error_code(),
              StatusCode::NOT_FOUND);
    v1::WatchJobRequest watch_req;
    watch_req.set_job_id(12345);
    ctx = context();
    auto reader = m_stub->WatchJob(ctx.get(), watch_req);
    v1::JobProgress p;
    while (reader->Read(&p)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), StatusCode::NOT_FOUND);
    v1::EvictTablesRequest evict_req;  // neither keys nor age
    v1::EvictTablesResponse evict;
    ctx = context();
    EXPECT_EQ(m_stub->EvictTables(ctx.get(), evict_req, &evict).error_code(),
              StatusCode::INVALID_ARGUMENT);
    evict_req.add_table_keys(key);
    ctx = context();
    ASSERT_TRUE(m_stub->EvictTables(ctx.get(), evict_req, &evict).ok());
    EXPECT_EQ(evict.skipped_keys_size(), 1);
    expect_still_serving();
}

// The grpc.health.v1 and reflection services answer (called generically: their protos
// are not installed as headers on Debian 12).
TEST_F(ServerErrors, HealthAndReflectionAreOn) {
    auto channel = net::insecure_channel("127.0.0.1:" + std::to_string(m_server.port()),
                                         grpc::ChannelArguments());
    grpc::GenericStub generic(channel);
    // HealthCheckRequest{service = ""} is the empty message.
    grpc::ByteBuffer request_buffer;
    grpc::ByteBuffer response_buffer;
    grpc::Slice empty("", 0);
    request_buffer = grpc::ByteBuffer(&empty, 1);
    auto ctx = context();
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    grpc::Status health;
    generic.UnaryCall(ctx.get(), "/grpc.health.v1.Health/Check", grpc::StubOptions(),
                      &request_buffer, &response_buffer, [&](grpc::Status s) {
                          std::lock_guard<std::mutex> lock(m);
                          health = s;
                          done = true;
                          cv.notify_all();
                      });
    {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return done; });
    }
    ASSERT_TRUE(health.ok()) << health.error_message();
    std::vector<grpc::Slice> slices;
    ASSERT_TRUE(response_buffer.Dump(&slices).ok());
    std::string body;
    for (const auto& s : slices)
        body.append(reinterpret_cast<const char*>(s.begin()), s.size());
    EXPECT_EQ(body, std::string("\x08\x01", 2));  // status = SERVING

    // ServerReflectionInfo(list_services = "") lists caustics.v1.CacheService.
    grpc::CompletionQueue cq;
    auto rctx = context();
    auto call = generic.PrepareCall(rctx.get(),
                                    "/grpc.reflection.v1alpha.ServerReflection/"
                                    "ServerReflectionInfo",
                                    &cq);
    void* tag = nullptr;
    bool ok = false;
    call->StartCall(reinterpret_cast<void*>(1));
    ASSERT_TRUE(cq.Next(&tag, &ok) && ok);
    grpc::Slice list_services(std::string("\x3a\x00", 2));  // field 7, empty string
    grpc::ByteBuffer reflection_request(&list_services, 1);
    call->Write(reflection_request, reinterpret_cast<void*>(2));
    ASSERT_TRUE(cq.Next(&tag, &ok) && ok);
    grpc::ByteBuffer reflection_response;
    call->Read(&reflection_response, reinterpret_cast<void*>(3));
    ASSERT_TRUE(cq.Next(&tag, &ok) && ok);
    slices.clear();
    ASSERT_TRUE(reflection_response.Dump(&slices).ok());
    body.clear();
    for (const auto& s : slices)
        body.append(reinterpret_cast<const char*>(s.begin()), s.size());
    EXPECT_NE(body.find("caustics.v1.CacheService"), std::string::npos);
    EXPECT_NE(body.find("grpc.health.v1.Health"), std::string::npos);
    rctx->TryCancel();
    grpc::Status finish;
    call->Finish(&finish, reinterpret_cast<void*>(4));
    cq.Next(&tag, &ok);
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
}

TEST(ServerAuth, TokenIsRequiredWhenConfigured) {
    TempDir dir;
    service::HostOptions o;
    o.token = "correct-horse-battery-staple";
    InProcessServer server(dir.path() / "cache.db", {}, o);
    auto stub = server.stub();
    v1::GetStatsResponse resp;
    auto ctx = context();
    EXPECT_EQ(stub->GetStats(ctx.get(), v1::GetStatsRequest(), &resp).error_code(),
              StatusCode::UNAUTHENTICATED);
    ctx = context();
    ctx->AddMetadata("authorization", "Bearer wrong-token-of-some-length");
    EXPECT_EQ(stub->GetStats(ctx.get(), v1::GetStatsRequest(), &resp).error_code(),
              StatusCode::UNAUTHENTICATED);
    ctx = context();
    ctx->AddMetadata("authorization", "Bearer correct-horse-battery-staple");
    EXPECT_TRUE(stub->GetStats(ctx.get(), v1::GetStatsRequest(), &resp).ok());
}

}  // namespace
}  // namespace caustics::testing
