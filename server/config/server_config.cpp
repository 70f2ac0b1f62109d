// SPDX-License-Identifier: Apache-2.0
#include "server/config/server_config.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>

#include "common/util/host_port.h"
#include "server/config/token_file.h"

namespace caustics::config {
namespace {

tl::unexpected<Error> usage_error(const std::string& message) {
    return fail(ErrorCode::invalid_argument, message);
}

Result<std::uint64_t> parse_size(std::string_view name, std::string_view text) {
    std::uint64_t scale = 1;
    if (!text.empty()) {
        switch (text.back()) {
        case 'K': case 'k': scale = 1ull << 10; break;
        case 'M': case 'm': scale = 1ull << 20; break;
        case 'G': case 'g': scale = 1ull << 30; break;
        default: break;
        }
        if (scale != 1)
            text.remove_suffix(1);
    }
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty() ||
        v > UINT64_MAX / scale)
        return usage_error(std::string(name) + ": expected a size such as 4M, got '" +
                           std::string(text) + "'");
    return v * scale;
}

Result<long> parse_int(std::string_view name, std::string_view text, long lo, long hi) {
    long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty() || v < lo ||
        v > hi)
        return usage_error(std::string(name) + ": expected an integer in [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
                           std::string(text) + "'");
    return v;
}

}  // namespace

std::filesystem::path default_db_path() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    std::filesystem::path base = xdg && *xdg ? std::filesystem::path(xdg)
                                 : home && *home ? std::filesystem::path(home) / ".cache"
                                                 : std::filesystem::path(".");
    return base / "caustics" / "cache.db";
}

std::string server_usage() {
    return R"(Usage: caustics-server [options]
The caustics precompute cache service: stores meshes by content hash, computes bound
tables in a job queue, serves them over gRPC (caustics.v1.CacheService, health, reflection).

Common options:
  --listen ADDR          gRPC address HOST:PORT (default 127.0.0.1:50051; port 0 = any
                         free port; IPv6 in brackets: [::1]:50051; or unix:/path.sock).
                         Non-loopback needs --allow-remote and --token-file. A port
                         another process listens on is an error (exit 1)
  --db PATH              SQLite cache file on local disk (default
                         $XDG_CACHE_HOME/caustics/cache.db). One server per file: a DB
                         another server (or a render's embedded cache) holds is refused
                         (lock file PATH.lock)
  -t, --threads N        bounder threads per job, 1 to 4096 (default: all cores)
  --token-file PATH      shared secret; clients send "authorization: Bearer <token>"
                         (warning when others may read the file)
  --allow-remote         permit listening on non-loopback addresses (0.0.0.0, [::], ...)
  -h, --help             this text
  --version              print the version

Limits:
  --max-mesh-bytes SIZE  largest mesh upload in canonical bytes (default 256M)
  --max-message-bytes SIZE  largest gRPC message accepted (default 4M)
  --max-jobs N           precompute jobs running at once (default 1; each uses --threads)
  --max-queued N         jobs waiting at most; more get RESOURCE_EXHAUSTED (default 256)
  --grace SECONDS        on SIGTERM/SIGINT, how long running jobs may finish (default 30);
                         unfinished ones restart on the next start
  --idle-timeout SECONDS close a client connection that made no call for SECONDS
                         (default 600; 0 = never); clients reconnect on their next call.
                         Keepalive pings every 120 s drop peers silent for 20 s more

Options for scripting or debugging:
  --port-file PATH       write the bound TCP port there once listening (for 127.0.0.1:0);
                         a path that cannot be written is an error (exit 1)
  -v, --verbose          debug logs
  -q, --quiet            warnings and errors only, plus one progress line a minute
                         while a job runs (so a long precompute shows a sign of life)
)";
}

Result<Action> parse_server_args(std::span<const std::string_view> args, ServerConfig& c) {
    using Setter = std::function<Result<void>(std::string_view)>;
    const std::map<std::string_view, Setter> valued = {
        {"--listen", [&](std::string_view v) -> Result<void> {
             if (v.empty())
                 return usage_error("--listen: empty address");
             const bool unix_socket = v.starts_with("unix:") || v.starts_with("unix-abstract:");
             if (!unix_socket) {
                 // Port 0 = any free port; no default port (gRPC would pick 443).
                 if (auto parsed = parse_host_port(v, 0); !parsed)
                     return usage_error("--listen: " + parsed.error().message);
             } else if (v.substr(v.find(':') + 1).empty()) {
                 return usage_error("--listen: '" + std::string(v) + "' names no socket");
             }
             c.listen = std::string(v);
             return {};
         }},
        {"--db", [&](std::string_view v) -> Result<void> {
             if (v.empty())
                 return usage_error("--db: empty path");
             c.db = std::filesystem::path(v);
             return {};
         }},
        {"--threads", [&](std::string_view v) -> Result<void> {
             // The clients' rule (caustics-render, caustics-bounds): 1..4096; the default
             // (no flag) is all cores.
             CAUSTICS_TRY_ASSIGN(const long n, parse_int("--threads", v, 1, 4096));
             c.threads = static_cast<int>(n);
             return {};
         }},
        {"--token-file", [&](std::string_view v) -> Result<void> {
             c.token_file = std::filesystem::path(v);
             return {};
         }},
        {"--max-mesh-bytes", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(c.max_mesh_bytes, parse_size("--max-mesh-bytes", v));
             if (c.max_mesh_bytes < 24)
                 return usage_error("--max-mesh-bytes: at least 24 bytes");
             return {};
         }},
        {"--max-message-bytes", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(const std::uint64_t n, parse_size("--max-message-bytes", v));
             if (n < (64u << 10) || n > (1u << 30))
                 return usage_error("--max-message-bytes: between 64K and 1G");
             c.max_message_bytes = static_cast<int>(n);
             return {};
         }},
        {"--max-jobs", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(const long n, parse_int("--max-jobs", v, 1, 1024));
             c.max_jobs = static_cast<int>(n);
             return {};
         }},
        {"--max-queued", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(const long n, parse_int("--max-queued", v, 1, 1'000'000));
             c.max_queued = static_cast<std::size_t>(n);
             return {};
         }},
        {"--port-file", [&](std::string_view v) -> Result<void> {
             c.port_file = std::filesystem::path(v);
             return {};
         }},
        {"--idle-timeout", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(const long n, parse_int("--idle-timeout", v, 0, 86'400));
             c.idle_timeout_seconds = static_cast<int>(n);
             return {};
         }},
        {"--grace", [&](std::string_view v) -> Result<void> {
             CAUSTICS_TRY_ASSIGN(const long n, parse_int("--grace", v, 0, 86'400));
             c.grace_seconds = static_cast<double>(n);
             return {};
         }},
    };
    for (std::size_t k = 0; k < args.size(); ++k) {
        std::string_view arg = args[k];
        if (arg == "-h" || arg == "--help")
            return Action::help;
        if (arg == "--version")
            return Action::version;
        if (arg == "--allow-remote") {
            c.allow_remote = true;
            continue;
        }
        if (arg == "-v" || arg == "--verbose") {
            c.verbosity = 1;
            continue;
        }
        if (arg == "-q" || arg == "--quiet") {
            c.verbosity = -1;
            continue;
        }
        if (arg == "-t")
            arg = "--threads";
        std::string_view name = arg;
        std::optional<std::string_view> value;
        if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
            name = arg.substr(0, eq);
            value = arg.substr(eq + 1);
        }
        const auto it = valued.find(name);
        if (it == valued.end())
            return usage_error("unknown option '" + std::string(arg) + "' (see --help)");
        if (!value) {
            if (k + 1 >= args.size())
                return usage_error(std::string(name) + ": missing value");
            value = args[++k];
        }
        CAUSTICS_TRY(it->second(*value));
    }
    if (c.db.empty())
        c.db = default_db_path();
    return Action::run;
}

bool is_loopback_address(std::string_view listen) {
    if (listen.starts_with("unix:") || listen.starts_with("unix-abstract:"))
        return true;
    std::string_view host = listen;
    if (host.starts_with("ipv4:") || host.starts_with("ipv6:"))
        host.remove_prefix(5);
    if (host.starts_with("[")) {
        const auto close = host.find(']');
        return close != std::string_view::npos && host.substr(1, close - 1) == "::1";
    }
    if (const auto colon = host.rfind(':'); colon != std::string_view::npos)
        host = host.substr(0, colon);
    if (host == "localhost")
        return true;
    if (!host.starts_with("127."))
        return false;
    // 127.a.b.c with numeric parts only.
    int dots = 0;
    for (char ch : host) {
        if (ch == '.')
            ++dots;
        else if (ch < '0' || ch > '9')
            return false;
    }
    return dots == 3;
}

Result<void> check_listen_policy(const ServerConfig& c) {
    if (is_loopback_address(c.listen))
        return {};
    if (!c.allow_remote)
        return usage_error("--listen " + c.listen +
                           ": not a loopback address; pass --allow-remote (and --token-file) "
                           "to serve other machines");
    if (c.token_file.empty())
        return usage_error("--listen " + c.listen +
                           ": a non-loopback address needs --token-file (shared secret)");
    return {};
}

Result<std::string> load_token(const std::filesystem::path& path) {
    return read_token_file(path);
}

std::optional<std::string> token_file_warning(const std::filesystem::path& path) {
    std::error_code ec;
    const auto perms = std::filesystem::status(path, ec).permissions();
    if (ec || (perms & std::filesystem::perms::others_read) == std::filesystem::perms::none)
        return std::nullopt;
    return "--token-file " + path.string() +
           ": every user of this machine may read the shared secret; chmod 600 it";
}

}  // namespace caustics::config
