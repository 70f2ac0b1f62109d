// SPDX-License-Identifier: Apache-2.0
// caustics-bounds: loads a scene and computes its bound tables in-process (CONTRACT.md).
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "client/cli/scene_summary.h"
#include "common/scene/scene.h"

namespace {

constexpr const char* k_usage = R"(usage: caustics-bounds SCENE.json --csv OUT.csv [options]
       caustics-bounds SCENE.json --analyze

Computes every caustic bound table the scene calls for, in-process (no server), and
writes one CSV line per (cell, tuple) entry.

Common options:
  --csv OUT.csv    write the table entries (chain,light,receiver,i,j,object,triangle,
                   object2,triangle2,bound)
  --threads N      worker threads (default: all cores)
  --stats          print node counts, timings and entry counts

Options for scripting or debugging:
  --analyze        validate the scene, print its meshes (with content hashes), receivers
                   and the chains it calls for, then exit
  -h, --help       show this help
  --version        print the version

Exit status: 0 on success, 1 on bad input (the message names the file, line or field),
2 on a usage error or a feature that is not available yet.
)";

struct Options {
    std::string scene_path;
    std::optional<std::string> csv_path;
    std::optional<int> threads;
    bool stats = false;
    bool analyze = false;
};

[[noreturn]] void usage_error(const std::string& message) {
    std::fprintf(stderr, "caustics-bounds: %s\n(see caustics-bounds --help)\n",
                 message.c_str());
    std::exit(2);
}

int parse_positive_int(std::string_view flag, const char* text) {
    char* end = nullptr;
    const long value = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || value < 1 || value > 4096)
        usage_error(std::string(flag) + " expects an integer in [1, 4096], got '" + text +
                    "'");
    return static_cast<int>(value);
}

Options parse_options(int argc, char** argv) {
    Options options;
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
            std::printf("caustics-bounds %s\n", CAUSTICS_VERSION);
            std::exit(0);
        } else if (arg == "--csv") {
            options.csv_path = value(arg);
        } else if (arg == "--threads") {
            options.threads = parse_positive_int(arg, value(arg));
        } else if (arg == "--stats") {
            options.stats = true;
        } else if (arg == "--analyze") {
            options.analyze = true;
        } else if (arg.starts_with("-")) {
            usage_error("unknown option '" + std::string(arg) + "'");
        } else if (options.scene_path.empty()) {
            options.scene_path = arg;
        } else {
            usage_error("more than one scene given ('" + options.scene_path + "' and '" +
                        std::string(arg) + "')");
        }
    }
    if (options.scene_path.empty())
        usage_error("no scene given");
    if (!options.analyze && !options.csv_path)
        usage_error("--csv OUT.csv is required (or --analyze)");
    return options;
}

}  // namespace

int main(int argc, char** argv) {
    const Options options = parse_options(argc, argv);
    auto scene = caustics::scene::load_scene(options.scene_path);
    if (!scene) {
        std::fprintf(stderr, "caustics-bounds: error: %s\n", scene.error().message.c_str());
        return 1;
    }
    std::fputs(caustics::cli::summarize_scene(*scene).c_str(), stdout);
    if (options.analyze)
        return 0;
    std::fprintf(stderr,
                 "caustics-bounds: error: computing bound tables is not implemented yet "
                 "(it lands with the bounder issue); nothing was written. Use --analyze "
                 "to validate the scene.\n");
    return 2;
}
