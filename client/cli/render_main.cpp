// SPDX-License-Identifier: Apache-2.0
// caustics-render: renders a scene's caustics with the bound tables and writes EXR
// (CONTRACT.md). Tables come from acquire_tables (render_tables.h).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "client/cli/render_options.h"
#include "client/cli/render_output.h"
#include "client/cli/render_tables.h"
#include "client/cli/scene_summary.h"
#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/renderer.h"
#include "client/render/solve_recorder.h"
#include "common/scene/scene.h"
#include "common/util/parallel.h"

namespace {

using namespace caustics;

// Most passes of a --time-budget run without --spp (the budget ends it first).
constexpr int k_unlimited_spp = 1 << 30;

int error(const std::string& message) {
    std::fprintf(stderr, "caustics-render: error: %s\n", message.c_str());
    return 1;
}

// Returns an error message when the folder `path` would be written to does not exist.
std::optional<std::string> missing_folder(const std::string& flag, const std::string& path) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (parent.empty() || std::filesystem::is_directory(parent, ec))
        return std::nullopt;
    return flag + " " + path + ": folder " + parent.string() + " does not exist";
}

void print_stats(const render::RenderResult& r) {
    const auto& s = r.integrator;
    std::printf("estimator: %llu lookups, %llu tuples solved, %llu paths found, %llu "
                "visible, %llu solves over the work cap\n",
                static_cast<unsigned long long>(s.lookups),
                static_cast<unsigned long long>(s.tuples_solved),
                static_cast<unsigned long long>(s.paths_found),
                static_cast<unsigned long long>(s.paths_visible),
                static_cast<unsigned long long>(s.work_exceeded));
    if (r.photons_per_pass > 0)
        std::printf("light tracer: %llu photons per light per pass, %llu emitted, %llu "
                    "landed on receivers, %llu splatted\n",
                    static_cast<unsigned long long>(r.photons_per_pass),
                    static_cast<unsigned long long>(r.light.emitted),
                    static_cast<unsigned long long>(r.light.landed),
                    static_cast<unsigned long long>(r.light.splatted));
}

}  // namespace

int main(int argc, char** argv) {
    const cli::RenderOptions options = cli::parse_render_options(argc, argv);
    for (const auto& [flag, path] :
         {std::pair{std::string("--out"), options.out_path},
          std::pair{std::string("--preview"), options.preview_path.value_or("")}})
        if (!path.empty())
            if (auto missing = missing_folder(flag, path))
                return error(*missing);
    auto scene = scene::load_scene(options.scene_path);
    if (!scene)
        return error(scene.error().message);
    for (const std::string& w : scene->warnings)
        std::fprintf(stderr, "caustics-render: warning: %s\n", w.c_str());
    std::optional<render::Camera> camera;
    if (!options.irradiance_map) {
        auto made = render::Camera::create(scene->camera);
        if (!made)
            return error(scene->display_name + ": " + made.error().message);
        camera = *made;
        if (!scene->camera.specified && !options.quiet)
            std::fprintf(stderr, "caustics-render: warning: %s has no camera section; "
                                 "using the default camera\n",
                         scene->display_name.c_str());
    } else if (scene->receivers.empty()) {
        return error(scene->display_name + ": --irradiance-map needs a receiver");
    }
    if (!options.quiet)
        std::fputs(cli::summarize_scene(*scene).c_str(), stdout);
    const int threads = options.threads.value_or(default_thread_count());
    auto embree = render::EmbreeScene::build(*scene, "threads=" + std::to_string(threads));
    if (!embree)
        return error(scene->display_name + ": " + embree.error().message);

    // Tables (none in lighttrace mode: the light tracer needs no precompute).
    cli::AcquiredTables tables;
    if (options.mode != render::RenderMode::lighttrace) {
        cli::TableRequest request{options.server, threads, !options.quiet,
                                  options.require_server, options.cache_db};
        auto got = cli::acquire_tables(*scene, request);
        if (!got)
            return error(got.error().message);
        tables = std::move(*got);
        for (const std::string& w : tables.warnings)
            std::fprintf(stderr, "caustics-render: warning: %s\n", w.c_str());
        if (!options.quiet)
            std::printf("tables: %zu in %.2f s (%s)\n", tables.tables.size(),
                        tables.seconds, tables.source.c_str());
    } else if (options.server) {
        return error("--server: lighttrace mode uses no tables; omit --server");
    }

    render::IntegratorOptions integrator_options;
    integrator_options.mode = options.mode;
    integrator_options.gamma = {options.gamma_mode, options.gamma.value_or(scene->render.gamma)};
    integrator_options.max_specular_depth = options.max_specular_depth;
    std::optional<render::SolveRecorder> recorder;  // --record-solves
    if (options.record_solves) {
        recorder.emplace(options.record_lookups);
        integrator_options.solve_recorder = &*recorder;
    }
    auto integrator = render::Integrator::create(*scene, *embree, tables.tables,
                                                 integrator_options);
    if (!integrator)
        return error(integrator.error().message);
    std::optional<render::LightTracer> light_tracer;
    if (options.mode == render::RenderMode::lighttrace) {
        auto made = render::LightTracer::create(*scene, *embree, render::covered_chains(*scene));
        if (!made)
            return error(made.error().message);
        light_tracer = std::move(*made);
    }

    render::RenderSettings settings;
    settings.spp = options.spp.value_or(options.time_budget ? k_unlimited_spp
                                                            : scene->render.spp);
    settings.time_budget = options.time_budget.value_or(0.0);
    settings.threads = threads;
    settings.seed = options.seed.value_or(scene->render.seed);
    settings.tile = options.tile;
    settings.photons_per_pass = options.photons;
    settings.progress = !options.quiet;
    const render::LightTracer* lt = light_tracer ? &*light_tracer : nullptr;
    auto result = options.irradiance_map
                      ? render::render_irradiance_maps(*scene, *integrator, lt, settings)
                      : render::render_image(*camera, *integrator, lt, settings);
    if (!result)
        return error(result.error().message);

    auto hash = cli::scene_hash(options.scene_path, *scene);
    if (!hash)
        return error(hash.error().message);
    cli::Provenance provenance;
    provenance.scene_hash = *hash;
    for (const table::Table& t : tables.tables)
        provenance.tables.push_back(&t);
    provenance.precompute_seconds = tables.seconds;
    provenance.gamma =
        options.mode == render::RenderMode::bounded ? integrator_options.gamma.value : 0.0;
    std::vector<std::string> written;
    for (std::size_t f = 0; f < result->films.size(); ++f) {
        const int receiver = options.irradiance_map ? static_cast<int>(f) : -1;
        const std::string path =
            options.irradiance_map
                ? cli::map_output_path(options.out_path, f, result->films.size())
                : options.out_path;
        const auto attributes = cli::render_attributes(options, settings, *result,
                                                       result->films[f], provenance, receiver);
        if (auto w = cli::write_film(path, result->films[f], attributes); !w) {
            for (const std::string& done : written)  // no partial set of maps
                std::filesystem::remove(done);
            return error(w.error().message);
        }
        written.push_back(path);
    }
    if (options.preview_path) {
        if (auto w = image::write_png_preview(*options.preview_path, result->films[0].mean,
                                              options.exposure);
            !w)
            return error(w.error().message);
    }
    if (recorder) {
        const solve::SolveRecordFile recorded = recorder->file();
        if (auto w = solve::write_solve_records(*options.record_solves, recorded); !w)
            return error(w.error().message);
        if (!options.quiet)
            std::printf("recorded %zu solves of %llu lookups in %s\n", recorded.records.size(),
                        static_cast<unsigned long long>(recorded.lookups),
                        options.record_solves->c_str());
    }
    if (options.stats)
        print_stats(*result);
    if (!options.quiet) {
        std::printf("rendered %d spp in %.2f s (%s", result->passes, result->seconds,
                    cli::mode_name(options.mode));
        if (options.mode == render::RenderMode::bounded)
            std::printf(", gamma %s %g", cli::gamma_mode_name(options.gamma_mode),
                        integrator_options.gamma.value);
        std::printf("); precompute %.2f s\n", tables.seconds);
        for (const std::string& path : written)
            std::printf("wrote %s\n", path.c_str());
        if (options.preview_path)
            std::printf("wrote %s\n", options.preview_path->c_str());
    }
    return 0;
}
