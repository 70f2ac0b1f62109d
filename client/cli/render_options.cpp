// SPDX-License-Identifier: Apache-2.0
#include "client/cli/render_options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string_view>

namespace caustics::cli {
namespace {

constexpr const char* k_usage =
    R"(usage: caustics-render SCENE.json --out OUT.exr [options]

Renders the scene's caustics with the precomputed Bernstein bound tables (from the
cache service: embedded on a local DB, or --server) and writes an OpenEXR file: RGB (all
light), the AOVs "caustic" (the caustic at directly seen receiver points) and "variance"
(of the RGB mean over passes), and provenance attributes (scene hash, table keys, mode,
spp, gamma, seed, timings, version, tile).

Common options:
  --out OUT.exr        output file (with --irradiance-map and several receivers:
                       OUT.<receiver>.exr per receiver)
  --spp N              passes of one sample per pixel (default: the scene's render.spp)
  --time-budget SEC    render whole passes while the next one is expected to end within
                       SEC seconds of rendering (precompute not counted); --spp, if
                       given, still caps the passes
  --mode M             bounded (default): tuples drawn with P = min(gamma B, 1);
                       enumerate: every listed tuple solved (P = 1), the reference;
                       lighttrace: plain light tracing from the lights (no tables)
  --gamma G            the value of the gamma rule (default: the scene's render.gamma)
  --gamma-mode M       fixed (default): P = min(G B, 1) with one global gamma G, the
                       optimum of the total variance proxy for a given number of solves
                       (the paper's choice; see common/table/cell_sampler.h);
                       expected-samples: per cell, gamma such that G tuples are expected;
                       variance-target: per cell, the fewest solves whose variance proxy
                       sum B^2 (1/P - 1) is <= G (both need --gamma)
  --seed S             random seed (default: the scene's render.seed)
  --threads N          worker threads (default: all cores)
  --irradiance-map     no camera: per receiver, res x res pixels, pixel (i, j) = the mean
                       caustic irradiance (W/m^2) over cell (i, j)
  --preview OUT.png    also write a tone-mapped sRGB preview of the RGB image
  --tile I/N           render only part I of N (0 <= I < N): image rows
                       [floor(I H / N), floor((I+1) H / N)), zero elsewhere, so the N
                       files sum to the whole image (cell rows for --irradiance-map)

Options for scripting or debugging:
  --server HOST:PORT   get the tables from a remote cache service (caustics-server);
                       default: the same service embedded, on a local cache DB
  --cache-db PATH      the embedded cache's SQLite file (default
                       $XDG_CACHE_HOME/caustics/cache.db, else ~/.cache/caustics/cache.db)
  --require-server     fail when the cache service cannot deliver the tables, instead of
                       computing them in-process (same result, not cached)
  --exposure EV        preview exposure in stops (default 0)
  --photons N          lighttrace photons per light per pass (default: one per pixel,
                       or per cell for --irradiance-map)
  --max-specular-depth N  specular bounces along camera paths (default 10)
  --stats              print estimator and light-tracer counters
  -q, --quiet          no scene summary and no progress bar
  -h, --help           show this help
  --version            print the version

Exit status: 0 on success, 1 on bad input or a failed render (the message names the
file, field or flag; no output file is left behind), 2 on a usage error.
)";

[[noreturn]] void usage_error(const std::string& message) {
    std::fprintf(stderr, "caustics-render: %s\n(see caustics-render --help)\n",
                 message.c_str());
    std::exit(2);
}

long long parse_int(std::string_view flag, const char* text, long long lo, long long hi) {
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || value < lo || value > hi)
        usage_error(std::string(flag) + " expects an integer in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "], got '" + text + "'");
    return value;
}

std::uint64_t parse_u64(std::string_view flag, const char* text) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long value = std::strtoull(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || text[0] == '-')
        usage_error(std::string(flag) + " expects a non-negative integer, got '" + text +
                    "'");
    return value;
}

double parse_double(std::string_view flag, const char* text, bool allow_zero) {
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(value) || value < 0.0 ||
        (!allow_zero && value == 0.0))
        usage_error(std::string(flag) + " expects a " +
                    (allow_zero ? "non-negative" : "positive") + " number, got '" + text +
                    "'");
    return value;
}

render::TileSpec parse_tile(const char* text) {
    const std::string_view s = text;
    const auto slash = s.find('/');
    const std::string bad = std::string("--tile expects I/N with 0 <= I < N, got '") + text + "'";
    if (slash == std::string_view::npos || slash == 0 || slash + 1 == s.size())
        usage_error(bad);
    const std::string i(s.substr(0, slash)), n(s.substr(slash + 1));
    for (char c : i + n)
        if (c < '0' || c > '9')
            usage_error(bad);
    const long long index = std::strtoll(i.c_str(), nullptr, 10);
    const long long count = std::strtoll(n.c_str(), nullptr, 10);
    if (i.size() > 9 || n.size() > 9 || count < 1 || index >= count)
        usage_error(bad);
    return render::TileSpec{static_cast<int>(index), static_cast<int>(count)};
}

}  // namespace

const char* mode_name(render::RenderMode mode) {
    switch (mode) {
    case render::RenderMode::bounded: return "bounded";
    case render::RenderMode::enumerate: return "enumerate";
    case render::RenderMode::lighttrace: return "lighttrace";
    }
    return "?";
}

const char* gamma_mode_name(table::GammaChoice::Mode mode) {
    switch (mode) {
    case table::GammaChoice::fixed: return "fixed";
    case table::GammaChoice::expected_samples: return "expected-samples";
    case table::GammaChoice::variance_target: return "variance-target";
    }
    return "?";
}

RenderOptions parse_render_options(int argc, char** argv) {
    RenderOptions o;
    for (int k = 1; k < argc; ++k) {
        const std::string_view arg = argv[k];
        auto value = [&](std::string_view flag) -> const char* {
            if (k + 1 >= argc)
                usage_error(std::string(flag) + " needs a value");
            return argv[++k];
        };
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            std::exit(0);
        } else if (arg == "--version") {
            std::printf("caustics-render %s\n", CAUSTICS_VERSION);
            std::exit(0);
        } else if (arg == "--out") {
            o.out_path = value(arg);
        } else if (arg == "--server") {
            o.server = value(arg);
        } else if (arg == "--require-server") {
            o.require_server = true;
        } else if (arg == "--cache-db") {
            o.cache_db = value(arg);
        } else if (arg == "--spp") {
            o.spp = static_cast<int>(parse_int(arg, value(arg), 1, 1 << 24));
        } else if (arg == "--time-budget") {
            o.time_budget = parse_double(arg, value(arg), false);
        } else if (arg == "--gamma") {
            o.gamma = parse_double(arg, value(arg), true);
        } else if (arg == "--gamma-mode") {
            const std::string_view m = value(arg);
            if (m == "fixed")
                o.gamma_mode = table::GammaChoice::fixed;
            else if (m == "expected-samples")
                o.gamma_mode = table::GammaChoice::expected_samples;
            else if (m == "variance-target")
                o.gamma_mode = table::GammaChoice::variance_target;
            else
                usage_error("--gamma-mode expects fixed, expected-samples or "
                            "variance-target, got '" + std::string(m) + "'");
        } else if (arg == "--mode") {
            const std::string_view m = value(arg);
            if (m == "bounded")
                o.mode = render::RenderMode::bounded;
            else if (m == "enumerate")
                o.mode = render::RenderMode::enumerate;
            else if (m == "lighttrace")
                o.mode = render::RenderMode::lighttrace;
            else
                usage_error("--mode expects bounded, enumerate or lighttrace, got '" +
                            std::string(m) + "'");
        } else if (arg == "--seed") {
            o.seed = parse_u64(arg, value(arg));
        } else if (arg == "--threads") {
            o.threads = static_cast<int>(parse_int(arg, value(arg), 1, 4096));
        } else if (arg == "--tile") {
            o.tile = parse_tile(value(arg));
            o.tiled = true;
        } else if (arg == "--irradiance-map") {
            o.irradiance_map = true;
        } else if (arg == "--preview") {
            o.preview_path = value(arg);
        } else if (arg == "--exposure") {
            char* end = nullptr;
            const char* text = value(arg);
            o.exposure = std::strtod(text, &end);
            if (end == text || *end != '\0' || !std::isfinite(o.exposure))
                usage_error(std::string("--exposure expects a number, got '") + text + "'");
        } else if (arg == "--photons") {
            o.photons = static_cast<std::uint64_t>(
                parse_int(arg, value(arg), 1, std::numeric_limits<long long>::max()));
        } else if (arg == "--max-specular-depth") {
            o.max_specular_depth = static_cast<int>(parse_int(arg, value(arg), 0, 1000));
        } else if (arg == "--stats") {
            o.stats = true;
        } else if (arg == "-q" || arg == "--quiet") {
            o.quiet = true;
        } else if (arg.starts_with("-")) {
            usage_error("unknown option '" + std::string(arg) + "'");
        } else if (o.scene_path.empty()) {
            o.scene_path = arg;
        } else {
            usage_error("more than one scene given ('" + o.scene_path + "' and '" +
                        std::string(arg) + "')");
        }
    }
    if (o.scene_path.empty())
        usage_error("no scene given");
    if (o.out_path.empty())
        usage_error("--out OUT.exr is required");
    if (o.out_path.size() < 5 || o.out_path.substr(o.out_path.size() - 4) != ".exr")
        usage_error("--out must name a .exr file, got '" + o.out_path + "'");
    if (o.gamma_mode != table::GammaChoice::fixed && !o.gamma)
        usage_error(std::string("--gamma-mode ") + gamma_mode_name(o.gamma_mode) +
                    " needs --gamma (the expected tuples per lookup or the variance "
                    "target)");
    if (o.gamma && o.gamma_mode == table::GammaChoice::fixed && *o.gamma == 0.0)
        usage_error("--gamma must be > 0 in fixed mode");
    if (o.preview_path && o.irradiance_map)
        usage_error("--preview is for camera images, not --irradiance-map");
    return o;
}

}  // namespace caustics::cli
