// SPDX-License-Identifier: Apache-2.0
// caustics-render: renders a scene's caustics with the bound tables and writes EXR
// (CONTRACT.md). Tables come from acquire_tables (render_tables.h).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "client/cli/cli_outputs.h"
#include "client/cli/render_options.h"
#include "client/cli/render_output.h"
#include "client/cli/render_tables.h"
#include "client/cli/scene_summary.h"
#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/photon_budget.h"
#include "client/net/embedded.h"
#include "client/render/renderer.h"
#include "client/render/solve_recorder.h"
#include "common/bounds/table_compute.h"
#include "common/scene/scene.h"
#include "common/util/output_files.h"
#include "common/util/parallel.h"

namespace {

using namespace caustics;

// Most passes of a --time-budget run without --spp (the budget ends it first).
constexpr int k_unlimited_spp = 1 << 30;

int error(const std::string& message) {
    std::fprintf(stderr, "caustics-render: error: %s\n", message.c_str());
    return 1;
}

// Returns "chains R, TT" (distinct chains, first-seen order) or "no chain".
std::string describe_chains(const std::vector<render::CoveredChain>& covered) {
    std::vector<scene::Chain> seen;
    std::string out;
    for (const render::CoveredChain& c : covered)
        if (std::find(seen.begin(), seen.end(), c.chain) == seen.end()) {
            seen.push_back(c.chain);
            out += (out.empty() ? "chains " : ", ") + std::string(scene::chain_name(c.chain));
        }
    return out.empty() ? "no chain" : out;
}

// The files the render reads and writes, for the output checks (cli_outputs.h).
struct RenderFiles {
    std::vector<NamedPath> inputs;
    std::vector<NamedPath> outputs;  // the EXRs, then the preview
};

RenderFiles files_of(const cli::RenderOptions& options, const scene::Scene& scene) {
    RenderFiles f;
    f.inputs.push_back({"the scene", options.scene_path});
    for (std::size_t o = 0; o < scene.objects.size(); ++o)
        if (scene.objects[o].kind == scene::ObjectKind::mesh)
            f.inputs.push_back({"the mesh of objects[" + std::to_string(o) + "]",
                                scene.objects[o].mesh_path});
    if (options.server && options.server->token_file)
        f.inputs.push_back({"--token-file", *options.server->token_file});
    if (!options.server && options.mode != render::RenderMode::lighttrace) {
        if (options.cache_db)
            f.inputs.push_back({"--cache-db", *options.cache_db});
        else if (auto db = net::default_cache_db())
            f.inputs.push_back({"the cache DB", *db});
    }
    const std::size_t films = options.irradiance_map ? scene.receivers.size() : 1;
    for (std::size_t k = 0; k < films; ++k)
        f.outputs.push_back({"--out", options.irradiance_map
                                          ? cli::map_output_path(options.out_path, k, films)
                                          : options.out_path});
    if (options.preview_path)
        f.outputs.push_back({"--preview", *options.preview_path});
    if (options.record_solves)  // last: not an image ("wrote" lists the images)
        f.outputs.push_back({"--record-solves", *options.record_solves});
    return f;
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
    cli::RenderOptions options = cli::parse_render_options(argc, argv);
    auto scene = scene::load_scene(options.scene_path);
    if (!scene)
        return error(scene.error().message);
    if (!options.mode_given)  // the scene's render.mode (default auto; checked on load)
        options.mode = cli::mode_of_name(scene->render.mode).value_or(render::RenderMode::automatic);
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
    if (options.irradiance_map) {  // the maps' memory, as a camera image's (scene.h)
        const std::int64_t res = scene->caustics.grid_resolution;
        const auto cells = static_cast<std::int64_t>(scene->receivers.size()) * res * res;
        if (cells > scene::k_max_image_pixels)
            return error(scene->display_name + ": caustics.grid_resolution: --irradiance-map " +
                         "needs " + std::to_string(scene->receivers.size()) +
                         " receiver(s) x " + std::to_string(res) + "^2 = " +
                         std::to_string(cells) + " cells, over the limit of " +
                         std::to_string(scene::k_max_image_pixels) +
                         " (2^25, about 5 GiB of render memory)");
    }
    // Before any work: no output overwrites an input (exit 2), each can be written.
    const RenderFiles files = files_of(options, *scene);
    if (auto ok = cli::check_outputs("caustics-render", files.inputs, files.outputs); !ok)
        return error(ok.error().message);
    if (options.mode != render::RenderMode::lighttrace)  // the tables it will hold
        if (auto ok = bounds::check_table_sizes(*scene); !ok)
            return error(ok.error().message);
    if (!options.quiet)
        std::fputs(cli::summarize_scene(*scene).c_str(), stdout);
    const int threads = options.threads.value_or(default_thread_count());
    auto embree = render::EmbreeScene::build(*scene, "threads=" + std::to_string(threads));
    if (!embree)
        return error(scene->display_name + ": " + embree.error().message);

    // Tables (none in lighttrace mode: the light tracer needs no precompute).
    cli::AcquiredTables tables;
    if (options.mode != render::RenderMode::lighttrace) {
        cli::TableSource request{options.server, threads, !options.quiet,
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
    std::optional<render::LightTracer> light_tracer;
    const bool auto_image = options.mode == render::RenderMode::automatic && camera;
    // Auto mode's photons follow the tables' chains and the area lights' (which have no
    // tables); lighttrace mode needs no tables.
    std::vector<render::CoveredChain> covered =
        auto_image ? render::covered_chains(tables.tables) : render::covered_chains(*scene);
    if (auto_image)
        for (render::CoveredChain& c : render::area_covered_chains(*scene))
            covered.push_back(std::move(c));
    if (options.mode == render::RenderMode::lighttrace || auto_image) {
        auto made = render::LightTracer::create(*scene, *embree, covered);
        if (!made)
            return error(made.error().message);
        light_tracer = std::move(*made);
        if (options.mode == render::RenderMode::lighttrace && !options.quiet)
            std::printf("lighttrace: photons follow %s\n", describe_chains(covered).c_str());
    }
    std::uint64_t photons = options.photons;
    if (auto_image) {
        // Auto mode's photon budget (photon_budget.h), then the camera side's MIS inputs.
        const render::PilotView pilot = render::pilot_view(*scene, *embree, *camera, covered);
        if (photons == 0)
            photons = render::auto_photon_budget(pilot, render::k_max_photons_per_pass);
        std::vector<double> omegas;
        for (std::size_t l = 0; l < light_tracer->point_light_count(); ++l)
            omegas.push_back(light_tracer->cone(l).solid_angle);
        if (!options.quiet) {
            const double omega = omegas.empty() ? 0.0 : *std::max_element(omegas.begin(), omegas.end());
            std::printf("auto: %llu photons per light per pass (%s; %zu of %zu pixels see a "
                        "receiver; densities balance at about %.3g)\n",
                        static_cast<unsigned long long>(photons),
                        options.photons ? "--photons" : "photon_budget.h", pilot.seen,
                        pilot.pixels,
                        render::balanced_photon_count(pilot, integrator_options.gamma.value, omega));
        }
        if (photons == 0) {
            light_tracer.reset();  // nothing seen directly: bounded alone (weights 1)
        } else {
            integrator_options.mis.heuristic = options.mis;
            integrator_options.mis.camera = &*camera;
            integrator_options.mis.photons_per_sr = render::photons_per_steradian(photons, omegas);
            integrator_options.mis.area_photons = !scene->area_lights.empty();
        }
    }
    auto integrator = render::Integrator::create(*scene, *embree, tables.tables,
                                                 integrator_options);
    if (!integrator)
        return error(integrator.error().message);

    render::RenderSettings settings;
    settings.spp = options.spp.value_or(options.time_budget ? k_unlimited_spp
                                                            : scene->render.spp);
    settings.time_budget = options.time_budget.value_or(0.0);
    settings.threads = threads;
    settings.seed = options.seed.value_or(scene->render.seed);
    settings.tile = options.tile;
    settings.photons_per_pass = photons;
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
    provenance.gamma = options.mode == render::RenderMode::bounded ||
                               options.mode == render::RenderMode::automatic
                           ? integrator_options.gamma.value
                           : 0.0;
    // Every output is written to a temporary first and renamed only when all are done, so
    // a failure (e.g. of the preview) leaves none of them behind.
    StagedFiles staged;
    std::optional<solve::SolveRecordFile> recorded;
    for (std::size_t f = 0; f < result->films.size(); ++f) {
        const int receiver = options.irradiance_map ? static_cast<int>(f) : -1;
        const std::filesystem::path& path = files.outputs[f].path;
        const auto attributes = cli::render_attributes(options, settings, *result,
                                                       result->films[f], provenance, receiver);
        auto tmp = cli::stage_film(path, result->films[f], attributes);
        if (!tmp)
            return error(tmp.error().message);
        staged.add(*tmp, path);
    }
    if (options.preview_path) {
        auto tmp = image::stage_png_preview(*options.preview_path, result->films[0].mean,
                                            options.exposure);
        if (!tmp)
            return error(tmp.error().message);
        staged.add(*tmp, *options.preview_path);
    }
    if (recorder) {  // staged with the images: renamed only if everything was written
        recorded = recorder->file();
        const std::filesystem::path tmp = temp_path_next_to(*options.record_solves);
        if (auto w = solve::write_solve_records(tmp, *recorded); !w) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            return error(w.error().message);
        }
        staged.add(tmp, *options.record_solves);
    }
    if (auto committed = staged.commit(); !committed)
        return error(committed.error().message);
    if (recorded && !options.quiet)
        std::printf("recorded %zu solves of %llu lookups in %s\n", recorded->records.size(),
                    static_cast<unsigned long long>(recorded->lookups),
                    options.record_solves->c_str());
    if (options.stats)
        print_stats(*result);
    if (!options.quiet) {
        std::printf("rendered %d spp in %.2f s (%s", result->passes, result->seconds,
                    cli::mode_name(options.mode));
        if (options.mode == render::RenderMode::bounded ||
            options.mode == render::RenderMode::automatic)
            std::printf(", gamma %s %g", cli::gamma_mode_name(options.gamma_mode),
                        integrator_options.gamma.value);
        std::printf("); precompute %.2f s\n", tables.seconds);
        for (const NamedPath& out : files.outputs)
            if (out.name != "--record-solves")
                std::printf("wrote %s\n", out.path.c_str());
    }
    return 0;
}
