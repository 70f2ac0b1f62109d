// SPDX-License-Identifier: Apache-2.0
#include "tests/integration/worker_test_env.h"
#include "tests/support/test_scene.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <system_error>

namespace caustics::testing {
namespace {

// Returns a socket bound to 127.0.0.1:0 and its port.
std::pair<int, int> bound_loopback_socket() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    EXPECT_GE(fd, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    socklen_t len = sizeof addr;
    EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
    return {fd, ntohs(addr.sin_port)};
}

// The common frame of the test scenes: the 12 x 12 wall receiver at z = 3.
std::string scene_text(const std::string& lights, const std::string& objects,
                       const std::string& caustics) {
    return R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0, 0, -4], "target": [0, 0, 3], "width": 32, "height": 24},
  "lights": [)" + lights + R"(],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [)" + objects + R"(
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": )" + caustics + R"(
})";
}

constexpr const char* k_light0 =
    R"({"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]})";
constexpr const char* k_light1 =
    R"({"type": "point", "position": [-0.5, 0.5, 1.2], "intensity": [5, 5, 5]})";
constexpr const char* k_mirror0 = R"({"mesh": "plane_low.obj", "material": "mirror"},)";
constexpr const char* k_mirror1 = R"(
    {"mesh": "plane_low.obj", "material": "mirror",
     "transform": {"scale": 0.5, "translate": [0.2, 0.3, 0.4]}},)";

}  // namespace

TempDir::TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/caustics-worker-XXXXXX";
    char* made = ::mkdtemp(pattern.data());
    EXPECT_NE(made, nullptr);
    m_path = pattern;
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
}

scene::Scene load_scene_text(const std::string& text) {
    return caustics::testing::parse_test_scene(text, "worker_test.json");
}

std::string mirror_scene(int res, int mirrors, int lights) {
    std::string light_list = k_light0;
    if (lights > 1)
        light_list += std::string(", ") + k_light1;
    std::string objects = k_mirror0;
    if (mirrors > 1)
        objects += k_mirror1;
    // R only: two mirrors that see each other would also call for RR under "auto", whose
    // pair table these cache tests do not need.
    return scene_text(light_list, objects,
                      R"({"effects": ["R"], "grid_resolution": )" + std::to_string(res) +
                          R"(, "alpha": 2.0, "sigma": 1e-4, "min_box": 1e-2, "tolerance": 0.5})");
}

std::string mirror_and_glass_scene() {
    const std::string glass = R"(
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": 0.3, "translate": [0.3, -0.5, 2.2]}},)";
    return scene_text(k_light0, k_mirror0 + glass,
                      R"({"effects": ["R", "T"], "grid_resolution": 32, "alpha": 8.0,
               "sigma": 1e-2, "min_box": 0.1, "tolerance": 0.5})");
}

void replace_first(std::string& text, std::string_view from, std::string_view to) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
        ADD_FAILURE() << "not in the text: " << from;
        return;
    }
    text.replace(at, from.size(), to);
}

int closed_port() {
    const auto [fd, port] = bound_loopback_socket();
    ::close(fd);
    return port;
}

SilentListener::SilentListener() {
    std::tie(m_fd, m_port) = bound_loopback_socket();
    EXPECT_EQ(::listen(m_fd, 16), 0);
}

SilentListener::~SilentListener() { ::close(m_fd); }

}  // namespace caustics::testing
