// SPDX-License-Identifier: Apache-2.0
// caustics-merge: assembles a frame from the N tile EXRs of `caustics-render --tile I/N`
// (README "Tiles"). Every part is full size and zero outside its rows, so the frame is the
// channel-by-channel sum of the parts (RGB, `caustic`, and `variance`, which adds because
// the parts' pixels are disjoint). Refuses parts of different renders (size, layers, scene
// hash, table keys, mode, gamma, seed, spp) and an incomplete or repeated set of tiles.
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "client/cli/cli_outputs.h"
#include "client/image/exr_io.h"
#include "common/util/excerpt.h"
#include "common/util/output_files.h"

namespace {

using caustics::image::ExrAttributes;
using caustics::image::ExrImage;
using caustics::image::Image;

constexpr const char* k_usage = R"(usage: caustics-merge --out FRAME.exr PART.exr...

Sums the tile EXRs of one render (caustics-render --tile I/N, every I from 0 to N-1 once)
into the whole frame. The attributes of part 0 are kept, with tile 0/1, the frame's rows,
render_seconds summed over the parts and merged_parts = N.

  --out FRAME.exr   output file (written to a temporary file, then renamed; it must
                    not be one of the parts, and an existing FRAME.exr must be a
                    regular file: checked before any part is read)
  -h, --help        show this help
Exit status: 0 on success, 1 on unreadable or mismatched parts, 2 on a usage error.
)";

// Attributes that must agree between the parts of one render.
constexpr const char* k_same[] = {"scene_hash", "table_keys", "mode", "gamma_mode", "gamma",
                                  "seed", "spp", "image", "tile_count"};

// An attribute as text for messages: escaped and cut (a part's strings are file data).
std::string text_of(const ExrAttributes& a, const std::string& name) {
    for (const auto& [k, v] : a.strings)
        if (k == name) return caustics::excerpt(v);
    for (const auto& [k, v] : a.numbers)
        if (k == name) return std::to_string(v);
    return "(absent)";
}

double number_of(const ExrAttributes& a, const std::string& name, double fallback) {
    for (const auto& [k, v] : a.numbers)
        if (k == name) return v;
    return fallback;
}

void set_number(ExrAttributes* a, const std::string& name, double value) {
    for (auto& [k, v] : a->numbers)
        if (k == name) {
            v = value;
            return;
        }
    a->numbers.emplace_back(name, value);
}

void set_string(ExrAttributes* a, const std::string& name, const std::string& value) {
    for (auto& [k, v] : a->strings)
        if (k == name) {
            v = value;
            return;
        }
    a->strings.emplace_back(name, value);
}

int fail(const std::string& message, int code = 1) {
    std::fprintf(stderr, "caustics-merge: %s\n", message.c_str());
    return code;
}

void add_into(Image* sum, const Image& part) {
    for (std::size_t k = 0; k < sum->rgb.size(); ++k) sum->rgb[k] += part.rgb[k];
}

}  // namespace

int main(int argc, char** argv) {
    std::string out;
    std::vector<std::string> parts;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        } else if (arg == "--out") {
            if (k + 1 >= argc) return fail("--out needs a value (see caustics-merge --help)", 2);
            out = argv[++k];
        } else if (!arg.empty() && arg[0] == '-') {
            return fail("unknown option '" + arg + "' (see caustics-merge --help)", 2);
        } else {
            parts.push_back(arg);
        }
    }
    if (out.empty() || parts.empty())
        return fail("need --out FRAME.exr and at least one PART.exr (see caustics-merge --help)", 2);

    // Before reading: --out is none of the parts (exit 2) and can be written.
    std::vector<caustics::NamedPath> inputs;
    for (const std::string& path : parts)
        inputs.push_back({"part", path});
    if (auto ok = caustics::cli::check_outputs("caustics-merge", inputs, {{"--out", out}}); !ok)
        return fail(ok.error().message);

    // One part in memory at a time besides the frame (a frame of N parts needs two
    // images, not N + 1).
    auto first_read = caustics::image::read_exr(parts[0]);
    if (!first_read) return fail(first_read.error().message);
    ExrImage frame = std::move(*first_read);
    const ExrAttributes first = frame.attributes;
    const auto count = static_cast<long>(number_of(first, "tile_count", -1));
    if (count != static_cast<long>(parts.size()))
        return fail(parts[0] + " is a part of " + std::to_string(count) + " tiles, but " +
                    std::to_string(parts.size()) + " part(s) were given");
    std::set<long> seen;
    double render_seconds = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
        ExrImage read;
        if (p > 0) {
            auto exr = caustics::image::read_exr(parts[p]);
            if (!exr) return fail(exr.error().message);
            read = std::move(*exr);
        }
        const ExrImage& im = p == 0 ? frame : read;
        if (im.rgb.width != frame.rgb.width || im.rgb.height != frame.rgb.height ||
            im.aovs.size() != frame.aovs.size())
            return fail(parts[p] + ": size or layers differ from " + parts[0]);
        for (std::size_t a = 0; a < im.aovs.size(); ++a)
            if (im.aovs[a].first != frame.aovs[a].first)
                return fail(parts[p] + ": layer '" + im.aovs[a].first + "' is not in " + parts[0]);
        for (const char* name : k_same)
            if (text_of(im.attributes, name) != text_of(first, name))
                return fail(parts[p] + ": " + name + " " + text_of(im.attributes, name) +
                            " differs from " + parts[0] + "'s " + text_of(first, name) +
                            " (not one render)");
        const auto index = static_cast<long>(number_of(im.attributes, "tile_index", -1));
        if (index < 0 || index >= count || !seen.insert(index).second)
            return fail(parts[p] + ": tile index " + std::to_string(index) +
                        " is out of range or repeated");
        render_seconds += number_of(im.attributes, "render_seconds", 0);
        if (p == 0) continue;
        add_into(&frame.rgb, read.rgb);
        for (std::size_t a = 0; a < frame.aovs.size(); ++a)
            add_into(&frame.aovs[a].second, read.aovs[a].second);
    }
    set_string(&frame.attributes, "tile", "0/1");
    set_number(&frame.attributes, "tile_index", 0);
    set_number(&frame.attributes, "tile_count", 1);
    set_number(&frame.attributes, "tile_first_row", 0);
    set_number(&frame.attributes, "tile_last_row", frame.rgb.height);
    set_number(&frame.attributes, "render_seconds", render_seconds);
    set_number(&frame.attributes, "merged_parts", static_cast<double>(parts.size()));

    std::vector<std::pair<std::string, const Image*>> aovs;
    for (const auto& [name, image] : frame.aovs) aovs.emplace_back(name, &image);
    if (auto written = caustics::image::write_exr(out, frame.rgb, aovs, frame.attributes);
        !written)
        return fail(written.error().message);
    std::printf("merged %zu parts into %s\n", parts.size(), out.c_str());
    return 0;
}
