// SPDX-License-Identifier: Apache-2.0
// What caustics-render writes: output file names, the scene hash and the EXR provenance
// attributes.
//
// Attributes (strings unless marked as numbers):
//   caustics_version, scene (path as given), scene_hash (32 hex digits, see scene_hash),
//   mode (bounded | enumerate | lighttrace), gamma_mode (fixed | expected-samples |
//   variance-target), seed (decimal), table_keys ("R/light/receiver=<32 hex>" per table,
//   comma-separated; empty in lighttrace mode), tile ("I/N"), image (camera |
//   irradiance-map), receiver (irradiance maps: the receiver index);
//   numbers: spp (passes done), gamma (the gamma rule's value; 0 in lighttrace and
//   enumerate mode), render_seconds, precompute_seconds (wall time to get the tables:
//   computed, or fetched from the cache; 0 in lighttrace mode), time_budget (0: none),
//   tile_index, tile_count, tile_first_row, tile_last_row (rows [first, last) rendered,
//   the rest is 0), photons_per_pass (per light; lighttrace only, else 0).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "client/cli/render_options.h"
#include "client/image/exr_io.h"
#include "client/render/renderer.h"
#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::cli {

// Returns XXH3-128 (32 hex digits) of "caustics-scene-hash/1", a NUL, the scene file's
// bytes and the mesh content hash of every object in object order, so that an edit of
// the JSON or of any OBJ it names changes it. Fails (io_error) if the file is unreadable.
Result<std::string> scene_hash(const std::filesystem::path& scene_path,
                               const scene::Scene& scene);

// Returns the file the irradiance map of `receiver` goes to: `out` itself for a scene
// with one receiver, else out with ".exr" replaced by ".<receiver>.exr".
std::string map_output_path(const std::string& out, std::size_t receiver,
                            std::size_t receiver_count);

// Everything the attributes record besides the options.
struct Provenance {
    std::string scene_hash;
    std::vector<const table::Table*> tables;
    double precompute_seconds = 0.0;
    double gamma = 0.0;
};

// Returns the provenance attributes of one output file (see the header comment);
// receiver < 0 for camera images.
image::ExrAttributes render_attributes(const RenderOptions& options,
                                       const render::RenderSettings& settings,
                                       const render::RenderResult& result,
                                       const render::FilmResult& film, const Provenance& p,
                                       int receiver);

// Writes the EXR of `film` (RGB = film.mean; AOVs "caustic" for camera images and
// "variance") with the attributes to a temporary file next to `path` (image::stage_exr)
// and returns it, for StagedFiles to rename. Fails (io_error) naming the path.
Result<std::filesystem::path> stage_film(const std::filesystem::path& path,
                                         const render::FilmResult& film,
                                         const image::ExrAttributes& attributes);

}  // namespace caustics::cli
