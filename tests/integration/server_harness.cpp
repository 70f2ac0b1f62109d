// SPDX-License-Identifier: Apache-2.0
#include "tests/integration/server_harness.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "client/net/grpc_channel.h"
#include "common/bounds/table_compute.h"
#include "common/bounds/table_key.h"
#include "client/net/table_spec.h"
#include "common/scene/mesh_hash.h"
#include "proto/codec/plan_codec.h"
#include "server/service/convert.h"
#include "tests/support/test_scene.h"

namespace caustics::testing {

TempDir::TempDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/caustics-server-XXXXXX";
    if (!mkdtemp(pattern.data()))
        throw std::runtime_error("mkdtemp failed");
    m_path = pattern;
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
}

std::string mirror_scene_json(const std::string& mesh, int res, double min_box) {
    std::ostringstream s;
    s << R"({"format": "caustics-scene/1",
      "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]}],
      "materials": {"mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
                    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
      "objects": [{"mesh": ")"
      << mesh << R"(", "material": "mirror"},
        {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
         "material": "wall", "receiver": true}],
      "caustics": {"effects": ["R"], "grid_resolution": )"
      << res << R"(, "min_box": )" << min_box << "}}";
    return s.str();
}

scene::Scene load_scene_json(const std::string& json) {
    return caustics::testing::parse_test_scene(json, "test_scene.json");
}

bounds::TablePlan plan_of(const scene::Scene& scene, scene::Chain chain) {
    for (const bounds::TablePlan& plan : net::scene_requests(scene).tables)
        if (plan.chain == chain && plan.light_index == 0 && plan.receiver.index == 0)
            return plan;
    throw std::runtime_error("the scene has no " + std::string(scene::chain_name(chain)) +
                             " table for light 0, receiver 0");
}

v1::PrecomputeSpec spec_of(const scene::Scene& scene, scene::Chain chain) {
    v1::PrecomputeSpec spec;
    codec::plan_to_proto(plan_of(scene, chain), &spec);
    return spec;
}

table::Table local_table(const scene::Scene& scene, scene::Chain chain) {
    bounds::ComputeOptions options;
    options.progress = false;
    return bounds::compute_table(scene, bounds::TableSpec{chain, 0, 0},
                                 bounds::bound_params_of(scene), options, nullptr);
}

std::unique_ptr<grpc::ClientContext> context(double seconds) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<long>(seconds * 1000)));
    return ctx;
}

std::unique_ptr<Stub> connect(int port) {
    // A distinct channel argument keeps gRPC from sharing one connection between stubs.
    grpc::ChannelArguments args;
    static std::atomic<int> channel_id{0};
    args.SetInt("caustics.test_channel", channel_id++);
    return v1::CacheService::NewStub(
        net::insecure_channel("127.0.0.1:" + std::to_string(port), args));
}

InProcessServer::InProcessServer(const std::filesystem::path& db,
                                 service::CoreOptions core_options,
                                 service::HostOptions host_options,
                                 store::OpenOptions store_options) {
    auto store = store::SqliteStore::open(db, store_options);
    if (!store)
        throw std::runtime_error(store.error().message);
    m_store = std::move(*store);
    m_core = std::make_unique<service::CacheCore>(*m_store, core_options);
    auto recovered = m_core->recover();
    if (!recovered)
        throw std::runtime_error(recovered.error().message);
    host_options.listen = "127.0.0.1:0";
    auto host = service::ServiceHost::start(*m_core, host_options);
    if (!host)
        throw std::runtime_error(host.error().message);
    m_host = std::move(*host);
}

InProcessServer::~InProcessServer() {
    m_host.reset();  // no more calls
    m_core.reset();  // waits for running jobs
    m_store.reset();
}

ChildServer::ChildServer(const std::filesystem::path& dir, const std::filesystem::path& db,
                         std::vector<std::string> extra_args, int port) {
    static int instance = 0;
    const std::string tag = std::to_string(instance++);
    const std::filesystem::path port_file = dir / ("port." + tag);
    m_log = dir / ("server." + tag + ".log");
    std::vector<std::string> args = {CAUSTICS_SERVER_BINARY, "--listen",
                                     "127.0.0.1:" + std::to_string(port),
                                     "--db", db.string(), "--port-file", port_file.string()};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    m_pid = fork();
    if (m_pid == 0) {
        const int fd = open(m_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv;
        for (auto& a : args)
            argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    // Wait for the port file (written atomically once the server listens).
    for (int k = 0; k < 3000 && m_port == 0; ++k) {
        std::ifstream in(port_file);
        if (!(in >> m_port))
            m_port = 0;
        int status = 0;
        if (m_port == 0 && waitpid(m_pid, &status, WNOHANG) == m_pid) {
            m_pid = -1;
            throw std::runtime_error("caustics-server exited early:\n" + log());
        }
        if (m_port == 0)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (m_port == 0)
        throw std::runtime_error("caustics-server did not start:\n" + log());
}

ChildServer::~ChildServer() {
    if (m_pid > 0)
        stop(SIGKILL);
}

int ChildServer::stop(int sig) {
    if (m_pid <= 0)
        return -1;
    kill(m_pid, sig);
    int status = 0;
    waitpid(m_pid, &status, 0);
    m_pid = -1;
    return status;
}

std::string ChildServer::log() const {
    std::ifstream in(m_log);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

grpc::Status upload_mesh(Stub& stub, const geometry::Mesh& mesh, std::size_t chunk,
                         v1::UploadMeshResponse* response) {
    const std::vector<std::uint8_t> bytes = scene::canonical_mesh_bytes(mesh);
    v1::UploadMeshResponse local;
    auto ctx = context();
    auto writer = stub.UploadMesh(ctx.get(), response ? response : &local);
    for (std::size_t offset = 0; offset == 0 || offset < bytes.size(); offset += chunk) {
        v1::UploadMeshRequest msg;
        if (offset == 0) {
            msg.set_mesh_hash(service::mesh_hash_bytes(scene::hash_mesh(mesh)));
            msg.set_total_bytes(bytes.size());
            msg.set_triangle_count(mesh.triangle_count());
        }
        const std::size_t n = std::min(chunk, bytes.size() - offset);
        msg.set_data(reinterpret_cast<const char*>(bytes.data() + offset), n);
        if (!writer->Write(msg))
            break;  // the server ended the call (e.g. it has the mesh already)
    }
    writer->WritesDone();
    return writer->Finish();
}

int upload_missing(Stub& stub, const scene::Scene& scene, scene::Chain chain) {
    const bounds::TablePlan plan = plan_of(scene, chain);
    v1::HasMeshesRequest req;
    for (const auto& o : plan.objects)
        req.add_mesh_hashes(service::mesh_hash_bytes(o.mesh_hash));
    v1::HasMeshesResponse resp;
    auto ctx = context();
    const grpc::Status s = stub.HasMeshes(ctx.get(), req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    int uploaded = 0;
    for (const auto& o : plan.objects) {
        const std::string h = service::mesh_hash_bytes(o.mesh_hash);
        if (std::find(resp.missing().begin(), resp.missing().end(), h) == resp.missing().end())
            continue;
        const grpc::Status u = upload_mesh(stub, scene.mesh_of(o.object_id));
        EXPECT_TRUE(u.ok()) << u.error_message();
        ++uploaded;
    }
    return uploaded;
}

v1::GetStatsResponse stats(Stub& stub) {
    v1::GetStatsResponse resp;
    auto ctx = context();
    const grpc::Status s = stub.GetStats(ctx.get(), v1::GetStatsRequest(), &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp;
}

grpc::Status request(Stub& stub, const v1::PrecomputeSpec& spec,
                     v1::RequestPrecomputeResponse* response) {
    v1::RequestPrecomputeRequest req;
    *req.mutable_spec() = spec;
    auto ctx = context();
    return stub.RequestPrecompute(ctx.get(), req, response);
}

std::vector<v1::JobProgress> watch(Stub& stub, const std::string& table_key) {
    v1::WatchJobRequest req;
    req.set_table_key(table_key);
    auto ctx = context(600.0);
    auto reader = stub.WatchJob(ctx.get(), req);
    std::vector<v1::JobProgress> out;
    v1::JobProgress msg;
    while (reader->Read(&msg))
        out.push_back(msg);
    const grpc::Status s = reader->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
}

grpc::Status fetch(Stub& stub, const std::string& table_key, std::vector<std::uint8_t>* bytes,
                   std::uint32_t first_band, std::vector<v1::TableBand>* bands, bool inspect) {
    v1::StreamTableRequest req;
    req.set_table_key(table_key);
    req.set_first_band(first_band);
    req.set_inspect(inspect);
    auto ctx = context(120.0);
    auto reader = stub.StreamTable(ctx.get(), req);
    v1::TableBand band;
    while (reader->Read(&band)) {
        bytes->insert(bytes->end(), band.data().begin(), band.data().end());
        if (bands) {
            band.clear_data();
            bands->push_back(band);
        }
    }
    return reader->Finish();
}

std::vector<std::uint8_t> obtain_table(Stub& stub, const scene::Scene& scene,
                                       scene::Chain chain) {
    upload_missing(stub, scene, chain);
    v1::RequestPrecomputeResponse resp;
    const grpc::Status s = request(stub, spec_of(scene, chain), &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    if (resp.state() != v1::TABLE_STATE_COMPLETE) {
        const auto progress = watch(stub, resp.table_key());
        EXPECT_FALSE(progress.empty());
        if (!progress.empty()) {
            EXPECT_EQ(progress.back().state(), v1::JOB_STATE_SUCCEEDED)
                << progress.back().error_message();
        }
    }
    std::vector<std::uint8_t> bytes;
    const grpc::Status f = fetch(stub, resp.table_key(), &bytes);
    EXPECT_TRUE(f.ok()) << f.error_message();
    return bytes;
}

}  // namespace caustics::testing
