// SPDX-License-Identifier: Apache-2.0
#include "client/cli/render_options.h"

#include <cstdlib>
#include <limits>
#include <optional>
#include <string_view>

#include "client/cli/cli_args.h"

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
  --spp N              passes of one sample per pixel, 1 to 16777216 (default: the
                       scene's render.spp)
  --time-budget SEC    render whole passes while the next one is expected to end within
                       SEC seconds of rendering (precompute not counted); --spp, if
                       given, still caps the passes
  --mode M             auto (default; or the scene's render.mode): bounded tuple
                       sampling and light-traced photons together, each caustic path
                       weighted by multiple importance sampling (--mis), caustics seen
                       through mirrors or water by bounded alone (docs/AUTO_MODE.md);
                       bounded: tuples drawn with P = min(gamma B, 1);
                       enumerate: every listed tuple solved (P = 1), the reference;
                       lighttrace: plain light tracing from the lights (no tables)
  --mis H              auto mode's heuristic: balance (default) or power
  --gamma G            the value of the gamma rule (default: the scene's render.gamma)
  --gamma-mode M       fixed (default): P = min(G B, 1) with one global gamma G, the
                       optimum of the total variance proxy for a given number of solves
                       (the paper's choice; see common/table/cell_sampler.h);
                       expected-samples: per cell, gamma such that G tuples are expected;
                       variance-target: per cell, the fewest solves whose variance proxy
                       sum B^2 (1/P - 1) is <= G (both need --gamma)
  --seed S             random seed, 0 to 18446744073709551615 (2^64 - 1; default: the
                       scene's render.seed)
  --threads N          worker threads, 1 to 4096 (default: all cores)
  --irradiance-map     no camera: per receiver, res x res pixels, pixel (i, j) = the mean
                       caustic irradiance (W/m^2) over cell (i, j); at most 2^25 cells
                       over all receivers (as a camera image: about 5 GiB of memory)
  --preview OUT.png    also write a tone-mapped sRGB preview of the RGB image
  --tile I/N           render only part I of N (0 <= I < N <= 999999999): image rows
                       [floor(I H / N), floor((I+1) H / N)), zero elsewhere, so the N
                       files sum to the whole image (cell rows for --irradiance-map)

Options for scripting or debugging:
  --server HOST:PORT   get the tables from a remote cache service (caustics-server);
                       default: the same service embedded, on a local cache DB
  --token-file PATH    with --server: send the shared secret in PATH (as the server's
                       --token-file: its first line, at least 16 characters)
  --cache-db PATH      the embedded cache's SQLite file (default
                       $XDG_CACHE_HOME/caustics/cache.db, else ~/.cache/caustics/cache.db)
  --require-server     fail when the cache service cannot deliver the tables, instead of
                       computing them in-process (same result, not cached)
  --exposure EV        preview exposure in stops (default 0)
  --photons N          photons per light per pass (lighttrace and auto mode),
                       1 to 17592186044416 (2^44: the photon streams' index; memory
                       stays bounded, the photons are traced in chunks of 4M) (default:
                       lighttrace one per pixel, or per cell for --irradiance-map;
                       auto 16 per pixel that sees a receiver directly, 0 if none:
                       client/render/photon_budget.h; auto --irradiance-map traces none)
  --max-specular-depth N  specular bounces along camera paths, 0 to 1000 (default 10)
  --stats              print estimator and light-tracer counters
  --record-solves FILE write the exact-solver calls of the first cell lookups to FILE
                       (replayed and timed by caustics-solve-bench)
  --record-lookups N   lookups --record-solves records, 1 to 1048576 (2^20: each of
                       their solves is held in memory, 240 bytes; default 20000)
  -q, --quiet          no scene summary and no progress bar (an embedded precompute
                       still prints one line a minute, as without a terminal)
  -h, --help           show this help
  --version            print the version

Outputs (--out, --preview, --record-solves) are checked before any work: one that is
the same file as an input (the scene, a mesh, the cache DB, the token file) or as another
output is a usage error; an existing output must be a regular file and its folder
writable. They are written to temporaries and renamed together at the end.

Exit status: 0 on success, 1 on bad input or a failed render (the message names the
file, field or flag; no output file is left behind), 2 on a usage error.
)";

// Returns the tile spelled "I/N" (decimal digits only, 0 <= I < N, at most 9 digits
// each), or nullopt.
std::optional<render::TileSpec> parse_tile(std::string_view s) {
    const auto slash = s.find('/');
    if (slash == std::string_view::npos || slash == 0 || slash + 1 == s.size())
        return std::nullopt;
    const std::string i(s.substr(0, slash)), n(s.substr(slash + 1));
    for (char c : i + n)
        if (c < '0' || c > '9')
            return std::nullopt;
    const long long index = std::strtoll(i.c_str(), nullptr, 10);
    const long long count = std::strtoll(n.c_str(), nullptr, 10);
    if (i.size() > 9 || n.size() > 9 || count < 1 || index >= count)
        return std::nullopt;
    return render::TileSpec{static_cast<int>(index), static_cast<int>(count)};
}

}  // namespace

const char* mode_name(render::RenderMode mode) {
    switch (mode) {
    case render::RenderMode::bounded: return "bounded";
    case render::RenderMode::enumerate: return "enumerate";
    case render::RenderMode::lighttrace: return "lighttrace";
    case render::RenderMode::automatic: return "auto";
    }
    return "?";
}

std::optional<render::RenderMode> mode_of_name(std::string_view name) {
    for (const render::RenderMode m :
         {render::RenderMode::automatic, render::RenderMode::bounded,
          render::RenderMode::enumerate, render::RenderMode::lighttrace})
        if (name == mode_name(m))
            return m;
    return std::nullopt;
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
    std::optional<std::string> token_file;
    ArgReader args("caustics-render", k_usage, CAUSTICS_VERSION, argc, argv);
    while (args.next()) {
        args.answer_help_or_version();
        const std::string_view arg = args.arg();
        if (arg == "--out") {
            o.out_path = args.value();
        } else if (arg == "--server") {
            o.server = RemoteService{args.host_port(), std::nullopt};
        } else if (arg == "--token-file") {
            token_file = args.value();
        } else if (arg == "--require-server") {
            o.require_server = true;
        } else if (arg == "--cache-db") {
            o.cache_db = args.value();
        } else if (arg == "--spp") {
            o.spp = static_cast<int>(args.integer(1, 1 << 24));
        } else if (arg == "--time-budget") {
            o.time_budget = args.number(NumberSign::positive);
        } else if (arg == "--gamma") {
            o.gamma = args.number(NumberSign::non_negative);
        } else if (arg == "--gamma-mode") {
            constexpr table::GammaChoice::Mode modes[] = {table::GammaChoice::fixed,
                                                          table::GammaChoice::expected_samples,
                                                          table::GammaChoice::variance_target};
            o.gamma_mode = modes[args.choice({"fixed", "expected-samples", "variance-target"})];
        } else if (arg == "--mode") {
            constexpr render::RenderMode modes[] = {
                render::RenderMode::automatic, render::RenderMode::bounded,
                render::RenderMode::enumerate, render::RenderMode::lighttrace};
            o.mode = modes[args.choice({"auto", "bounded", "enumerate", "lighttrace"})];
            o.mode_given = true;
        } else if (arg == "--mis") {
            constexpr render::MisHeuristic heuristics[] = {render::MisHeuristic::balance,
                                                           render::MisHeuristic::power};
            o.mis = heuristics[args.choice({"balance", "power"})];
        } else if (arg == "--seed") {
            o.seed = args.unsigned_integer();  // [0, 2^64 - 1]
        } else if (arg == "--threads") {
            o.threads = static_cast<int>(args.integer(1, 4096));
        } else if (arg == "--tile") {
            const char* text = args.value();
            const auto tile = parse_tile(text);
            if (!tile)
                args.usage_error(
                    std::string("--tile expects I/N with 0 <= I < N <= 999999999, got '") +
                    text + "'");
            o.tile = *tile;
            o.tiled = true;
        } else if (arg == "--irradiance-map") {
            o.irradiance_map = true;
        } else if (arg == "--preview") {
            o.preview_path = args.value();
        } else if (arg == "--exposure") {
            o.exposure = args.number(NumberSign::any);
        } else if (arg == "--photons") {
            o.photons = static_cast<std::uint64_t>(
                args.integer(1, static_cast<long long>(render::k_max_photons_per_pass)));
        } else if (arg == "--max-specular-depth") {
            o.max_specular_depth = static_cast<int>(args.integer(0, 1000));
        } else if (arg == "--stats") {
            o.stats = true;
        } else if (arg == "--record-solves") {
            o.record_solves = args.value();
        } else if (arg == "--record-lookups") {
            // Memory: every solve of a recorded lookup is kept (240 bytes, twice while
            // the file is written), so the lookups are capped (issue 14, defect 4).
            o.record_lookups = static_cast<std::uint64_t>(args.integer(1, 1LL << 20));
            o.record_lookups_given = true;
        } else if (arg == "-q" || arg == "--quiet") {
            o.quiet = true;
        } else {
            args.take_scene(o.scene_path);
        }
    }
    if (o.scene_path.empty())
        args.usage_error("no scene given");
    if (token_file && !o.server)
        args.usage_error("--token-file only applies to --server");
    if (token_file)
        o.server->token_file = token_file;
    if (o.out_path.empty())
        args.usage_error("--out OUT.exr is required");
    if (o.out_path.size() < 5 || o.out_path.substr(o.out_path.size() - 4) != ".exr")
        args.usage_error("--out must name a .exr file, got '" + o.out_path + "'");
    if (o.gamma_mode != table::GammaChoice::fixed && !o.gamma)
        args.usage_error(std::string("--gamma-mode ") + gamma_mode_name(o.gamma_mode) +
                         " needs --gamma (the expected tuples per lookup or the variance "
                         "target)");
    if (o.gamma && o.gamma_mode == table::GammaChoice::fixed && *o.gamma == 0.0)
        args.usage_error("--gamma must be > 0 in fixed mode");
    if (o.record_lookups_given && !o.record_solves)
        args.usage_error("--record-lookups only applies to --record-solves");
    if (o.preview_path && o.irradiance_map)
        args.usage_error("--preview is for camera images, not --irradiance-map");
    return o;
}

}  // namespace caustics::cli
