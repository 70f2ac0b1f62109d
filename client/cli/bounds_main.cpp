// SPDX-License-Identifier: Apache-2.0
// caustics-bounds: loads a scene and computes its bound tables in-process (CONTRACT.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "client/cli/bounds_report.h"
#include "client/cli/cli_args.h"
#include "client/cli/cli_outputs.h"
#include "client/cli/scene_summary.h"
#include "common/bounds/table_compute.h"
#include "common/scene/scene.h"
#include "common/table/table_csv.h"
#include "common/util/output_files.h"

namespace {

constexpr const char* k_usage = R"(usage: caustics-bounds SCENE.json --csv OUT.csv [options]
       caustics-bounds SCENE.json --analyze

Computes every caustic bound table the scene calls for, in-process (no server), and
writes one CSV line per (cell, tuple) entry.

Common options:
  --csv OUT.csv    write the table entries (chain,light,receiver,i,j,object,triangle,
                   object2,triangle2,bound); OUT.csv must not be the scene or a mesh
                   (exit 2), and its folder must be writable (checked before computing)
  --threads N      worker threads, 1 to 4096 (default: all cores)
  --stats          print node counts, timings and entry counts

Options for scripting or debugging:
  --analyze        validate the scene, print its meshes (with content hashes), receivers
                   and the chains it calls for, then exit
  --debug-key      print exactly what is hashed into each table's cache key
  --max-only       splat the reference's max over leaves (bounds ONE path per tuple, not
                   their sum; for measurements only, not a conservative table)
  -q, --quiet      no scene summary and no progress bar
  -h, --help       show this help
  --version        print the version

Exit status: 0 on success, 1 on bad input (the message names the file, line or field),
2 on a usage error.
)";

struct Options {
    std::string scene_path;
    std::optional<std::string> csv_path;
    std::optional<int> threads;
    bool stats = false;
    bool analyze = false;
    bool debug_key = false;
    bool max_only = false;
    bool quiet = false;
};

Options parse_options(int argc, char** argv) {
    Options options;
    caustics::cli::ArgReader args("caustics-bounds", k_usage, CAUSTICS_VERSION, argc, argv);
    while (args.next()) {
        args.answer_help_or_version();
        const std::string_view arg = args.arg();
        if (arg == "--csv") {
            options.csv_path = args.value();
        } else if (arg == "--threads") {
            options.threads = static_cast<int>(args.integer(1, 4096));
        } else if (arg == "--stats") {
            options.stats = true;
        } else if (arg == "--analyze") {
            options.analyze = true;
        } else if (arg == "--debug-key") {
            options.debug_key = true;
        } else if (arg == "--max-only") {
            options.max_only = true;
        } else if (arg == "-q" || arg == "--quiet") {
            options.quiet = true;
        } else {
            args.take_scene(options.scene_path);
        }
    }
    if (options.scene_path.empty())
        args.usage_error("no scene given");
    if (!options.analyze && !options.csv_path)
        args.usage_error("--csv OUT.csv is required (or --analyze)");
    return options;
}

// Writes the CSV to a temporary file next to `path`, then renames it into place, so a
// failure never leaves a partial file behind.
bool write_csv_file(const std::string& path, const std::vector<caustics::table::Table>& tables) {
    const std::string temporary = caustics::temp_path_next_to(path).string();
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) {
            std::fprintf(stderr, "caustics-bounds: error: %s: cannot open for writing\n",
                         temporary.c_str());
            return false;
        }
        std::vector<const caustics::table::Table*> pointers;
        for (const auto& t : tables)
            pointers.push_back(&t);
        auto written = caustics::table::write_csv(pointers, out);
        out.flush();
        if (!written || !out) {
            std::fprintf(stderr, "caustics-bounds: error: %s: write failed%s%s\n",
                         temporary.c_str(), written ? "" : ": ",
                         written ? "" : written.error().message.c_str());
            std::filesystem::remove(temporary);
            return false;
        }
    }
    if (auto replaced = caustics::replace_file(temporary, path); !replaced) {
        std::fprintf(stderr, "caustics-bounds: error: %s\n",
                     replaced.error().message.c_str());
        return false;
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    const Options options = parse_options(argc, argv);
    auto scene = caustics::scene::load_scene(options.scene_path);
    if (!scene) {
        std::fprintf(stderr, "caustics-bounds: error: %s\n", scene.error().message.c_str());
        return 1;
    }
    if (!options.quiet || options.analyze)
        std::fputs(caustics::cli::summarize_scene(*scene).c_str(), stdout);
    if (options.debug_key)
        std::fputs(caustics::cli::describe_keys(*scene).c_str(), stdout);
    if (options.analyze)
        return 0;
    // Before the computation: the CSV overwrites neither the scene nor a mesh (exit 2),
    // and its folder is writable.
    std::vector<caustics::NamedPath> inputs = {{"the scene", options.scene_path}};
    for (std::size_t o = 0; o < scene->objects.size(); ++o)
        if (scene->objects[o].kind == caustics::scene::ObjectKind::mesh)
            inputs.push_back({"the mesh of objects[" + std::to_string(o) + "]",
                              scene->objects[o].mesh_path});
    if (auto ok = caustics::cli::check_outputs("caustics-bounds", inputs,
                                               {{"--csv", *options.csv_path}});
        !ok) {
        std::fprintf(stderr, "caustics-bounds: error: %s\n", ok.error().message.c_str());
        return 1;
    }
    caustics::bounds::ComputeOptions compute;
    compute.threads = options.threads.value_or(0);
    compute.progress = !options.quiet;
    compute.max_only = options.max_only;
    auto result = caustics::bounds::compute_tables(*scene, compute);
    if (!result) {
        std::fprintf(stderr, "caustics-bounds: error: %s\n", result.error().message.c_str());
        return 1;
    }
    for (const auto& line : result->skipped)
        std::fprintf(stderr, "caustics-bounds: warning: %s\n", line.c_str());
    if (!scene->area_lights.empty())
        std::fprintf(stderr,
                     "caustics-bounds: warning: %zu area light(s) get no table: there are "
                     "no bounds over area lights yet (caustics-render solves every "
                     "triangle for them, P = 1)\n",
                     scene->area_lights.size());
    if (!write_csv_file(*options.csv_path, result->tables))
        return 1;
    if (options.stats)
        std::fputs(caustics::cli::describe_reports(*result).c_str(), stdout);
    std::size_t entries = 0;
    for (const auto& t : result->tables)
        entries += t.entry_count();
    if (!options.quiet)
        std::printf("wrote %zu entries of %zu table(s) to %s\n", entries,
                    result->tables.size(), options.csv_path->c_str());
    return 0;
}
