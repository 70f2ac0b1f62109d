// SPDX-License-Identifier: Apache-2.0
// Command line of caustics-render (CONTRACT.md): the options, their parser and --help.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "client/cli/render_tables.h"
#include "client/render/integrator.h"
#include "client/render/renderer.h"
#include "common/table/cell_sampler.h"

namespace caustics::cli {

struct RenderOptions {
    std::string scene_path;
    std::string out_path;                 // ends in .exr
    std::optional<RemoteService> server;  // --server [--token-file]; absent: embedded
    bool require_server = false;          // --require-server: no in-process fallback
    std::optional<std::string> cache_db;  // --cache-db PATH (embedded cache file)
    std::optional<int> spp;               // default: the scene's render.spp
    std::optional<double> time_budget;    // seconds
    std::optional<double> gamma;          // default: the scene's render.gamma (fixed)
    table::GammaChoice::Mode gamma_mode = table::GammaChoice::fixed;
    render::RenderMode mode = render::RenderMode::automatic;  // the scene's render.mode
    bool mode_given = false;              // --mode given (else the scene's render.mode)
    render::MisHeuristic mis = render::MisHeuristic::balance;  // --mis (auto mode)
    std::optional<std::uint64_t> seed;    // default: the scene's render.seed
    std::optional<int> threads;
    render::TileSpec tile;
    bool tiled = false;                   // --tile given
    bool irradiance_map = false;
    std::optional<std::string> preview_path;  // --preview OUT.png
    double exposure = 0.0;                // preview exposure in stops
    std::uint64_t photons = 0;            // --photons N per light per pass; 0: default
    int max_specular_depth = 10;
    bool stats = false;
    std::optional<std::string> record_solves;  // --record-solves FILE (issue 10 bench)
    std::uint64_t record_lookups = 20000;      // --record-lookups N
    bool record_lookups_given = false;
    bool quiet = false;
};

// Returns the options of argv. On -h/--help and --version prints to stdout and exits 0;
// on a usage error prints "caustics-render: <message>" to stderr and exits 2.
RenderOptions parse_render_options(int argc, char** argv);

// Returns "bounded", "enumerate", "lighttrace" or "auto".
const char* mode_name(render::RenderMode mode);
// Returns the mode named `name` (one of mode_name's), or nullopt.
std::optional<render::RenderMode> mode_of_name(std::string_view name);
// Returns "fixed", "expected-samples" or "variance-target".
const char* gamma_mode_name(table::GammaChoice::Mode mode);

}  // namespace caustics::cli
