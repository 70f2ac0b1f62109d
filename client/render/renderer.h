// SPDX-License-Identifier: Apache-2.0
// The render driver: passes over the image (or the receivers' cell grids), tiles on all
// threads, spp or a time budget, progress with ETA, and the film that averages passes.
//
// A pass gives every pixel one camera sample, SampleRng(seed, y * width + x, pass), and,
// in lighttrace mode, traces photons_per_pass photons per light (batches of
// k_photon_batch, SampleRng(seed ^ k_photon_domain, light << 32 | batch, pass)) whose
// splats are added in batch order. So an image depends only on (scene, tables, seed,
// passes), never on the thread count or the tiling, and the rows of a --tile run are
// bitwise the rows of the whole render.
//
// Tiles (--tile I/N, I in [0, N)): part I renders image rows [floor(I H / N),
// floor((I + 1) H / N)) (cell rows j for irradiance maps) and leaves the rest 0, so
// the N files of a split render sum to the whole image (pass counts may differ per part
// under a time budget; every pixel still belongs to exactly one part).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "client/image/exr_io.h"
#include "client/render/camera.h"
#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "common/scene/scene.h"

namespace caustics::render {

// Photons per work item of a lighttrace pass (one SampleRng stream each).
inline constexpr std::uint64_t k_photon_batch = 4096;
// Most photons per light per pass (--photons): the batch index must fit the 32 bits the
// stream key gives it (light << 32 | batch). Memory does not limit it: photon_pass
// holds the deposits of one chunk of batches at a time (renderer_passes.h).
inline constexpr std::uint64_t k_max_photons_per_pass = k_photon_batch << 32;  // 2^44
// XORed into the seed of photon streams, so they never share a key with pixel streams.
inline constexpr std::uint64_t k_photon_domain = 0x70686f746f6e73ull;  // "photons"

// Part `index` of `count` (0 <= index < count) of the rows of an image or a cell grid.
struct TileSpec {
    int index = 0;
    int count = 1;
};

// Returns the rows [first, last) of part `tile` of `rows` rows.
struct RowRange {
    int first = 0;
    int last = 0;
};
RowRange tile_rows(const TileSpec& tile, int rows);

struct RenderSettings {
    int spp = 16;               // passes; with a time budget, the most passes
    double time_budget = 0.0;   // seconds; > 0: no new pass once the next would end past it
    int threads = 0;            // 0: all cores
    std::uint64_t seed = 1;
    TileSpec tile;
    int tile_size = 16;         // square image tiles (work items) of this many pixels
    // Photons per light per pass with a light tracer; 0: the image's pixel count (the
    // cell count over all receivers for irradiance maps). Auto mode: photon_budget.h.
    std::uint64_t photons_per_pass = 0;
    // Irradiance maps: per-cell points from a randomly shifted (0, 2)-sequence (true) or
    // independent uniform points (false, for tests that need i.i.d. passes).
    bool stratified_cells = true;
    bool progress = true;       // progress bar with ETA on a terminal (stderr)
};

// An averaged film: the mean over passes per pixel (or cell) and the sample variance of
// that mean, s^2 / passes, from the per-pass values (exact for i.i.d. passes: camera
// samples and photons always, cells when not stratified; stratified cells are
// correlated across passes and the figure then typically overstates the error).
struct FilmResult {
    image::Image mean;       // total (images) or caustic irradiance (maps)
    image::Image caustic;    // images: the caustic AOV; maps: empty
    image::Image variance;   // of `mean`, per channel; zero with a single pass
    RowRange rows;           // the rows this tile rendered
};

struct RenderResult {
    std::vector<FilmResult> films;  // one (image) or one per receiver (maps)
    int passes = 0;                 // spp reached
    double seconds = 0.0;           // wall time of the passes
    IntegratorStats integrator;
    LightTraceStats light;
    std::uint64_t photons_per_pass = 0;  // per light; 0 without a light tracer
};

// Renders the camera image. `light_tracer` is non-null in lighttrace mode: its splats
// are added to total and caustic (camera paths then carry direct light only); and in
// auto mode, where each splat is weighted by Integrator::photon_weight and the camera
// side by w_B (mis_weights.h): the integrator's options.mis must then name `camera`'s
// N / Omega per light for this render's photons per pass (photon_budget.h), else
// invalid_argument. Null in auto mode: bounded alone.
// Fails (invalid_argument) on bad settings (spp < 1, a negative budget, a bad tile).
Result<RenderResult> render_image(const Camera& camera, const Integrator& integrator,
                                  const LightTracer* light_tracer,
                                  const RenderSettings& settings);

// Renders one res x res map per receiver: pixel (x = i, y = j) = the mean caustic
// irradiance over cell (i, j) (CONTRACT.md --irradiance-map). Without a light tracer:
// the mean of Integrator::caustic_irradiance at one point of the cell per pass. With
// one: cell flux / (N A_cell), the photon estimate of the cell mean. Fails as
// render_image.
Result<RenderResult> render_irradiance_maps(const scene::Scene& scene,
                                            const Integrator& integrator,
                                            const LightTracer* light_tracer,
                                            const RenderSettings& settings);

}  // namespace caustics::render
