// SPDX-License-Identifier: Apache-2.0
// caustics-server configuration: command-line parsing, the listen-address policy and the
// token file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "common/util/result.h"

namespace caustics::config {

inline constexpr std::string_view k_default_listen = "127.0.0.1:50051";

struct ServerConfig {
    std::string listen{k_default_listen};  // gRPC address
    std::filesystem::path db;              // SQLite file (default: default_db_path())
    int threads = 0;                       // bounder threads per job; 0 (no flag) = all cores
    int max_jobs = 1;                      // jobs running at once
    std::size_t max_queued = 256;          // queued jobs at most
    std::uint64_t max_mesh_bytes = std::uint64_t{256} << 20;
    int max_message_bytes = 4 << 20;       // gRPC receive limit
    std::filesystem::path token_file;      // shared secret; empty = none
    std::string token;                     // its contents (load_token)
    bool allow_remote = false;             // permit non-loopback listen addresses
    double grace_seconds = 30.0;           // shutdown: how long running jobs may finish
    int idle_timeout_seconds = 600;        // close connections idle this long; 0 = never
    int verbosity = 0;                     // -v: debug logs; -q: warnings only (-1)
    std::filesystem::path port_file;       // when set: the bound port is written there
};

// What the command line asks for.
enum class Action { run, help, version };

// Parses caustics-server's arguments (without argv[0]) into `config`. Options take a
// value as "--name VALUE" or "--name=VALUE"; sizes accept a K, M or G suffix (powers of
// 1024). Returns the action, or invalid_argument naming the bad option or value
// (unknown options are errors).
Result<Action> parse_server_args(std::span<const std::string_view> args, ServerConfig& config);

// Returns the --help text (grouped: common options, limits, scripting/debugging).
std::string server_usage();

// Returns ${XDG_CACHE_HOME:-$HOME/.cache}/caustics/cache.db (the embedded default too).
std::filesystem::path default_db_path();

// True for "unix:..." addresses and hosts 127.x.x.x, "localhost", "[::1]".
bool is_loopback_address(std::string_view listen);

// Returns success when `config` may listen where it asks: loopback always; any other
// address (0.0.0.0, [::], a LAN address) only with allow_remote and a token. Else
// invalid_argument saying which flag is missing.
Result<void> check_listen_policy(const ServerConfig& config);

// Reads the token file (config::read_token_file, token_file.h): its first line,
// surrounding whitespace trimmed. Fails io_error when unreadable, invalid_argument when
// empty or shorter than 16 characters.
Result<std::string> load_token(const std::filesystem::path& path);

// Returns a warning when the token file at `path` may be read by users other than its
// owner and group (mode o+r), else nullopt.
std::optional<std::string> token_file_warning(const std::filesystem::path& path);

}  // namespace caustics::config
