// SPDX-License-Identifier: Apache-2.0
// render_irradiance_maps (renderer.h): per receiver, the mean caustic irradiance over each
// cell of its res x res grid, from the integrator or the light tracer's photons.
#include <cmath>
#include <cstdint>
#include <limits>

#include "client/render/renderer.h"
#include "client/render/renderer_passes.h"

namespace caustics::render {
namespace {

// Van der Corput radical inverse in base 2 and the second Sobol' component (generator
// matrix: Pascal's triangle mod 2): together the (0, 2)-sequence in base 2, whose first
// 2^m points put one point in every elementary interval of area 2^-m (Kollig and Keller
// 2002, "Efficient multidimensional sampling").
double van_der_corput(std::uint32_t i) {
    std::uint32_t r = i;
    r = (r << 16) | (r >> 16);
    r = ((r & 0x00ff00ffu) << 8) | ((r & 0xff00ff00u) >> 8);
    r = ((r & 0x0f0f0f0fu) << 4) | ((r & 0xf0f0f0f0u) >> 4);
    r = ((r & 0x33333333u) << 2) | ((r & 0xccccccccu) >> 2);
    r = ((r & 0x55555555u) << 1) | ((r & 0xaaaaaaaau) >> 1);
    return static_cast<double>(r) * 0x1.0p-32;
}
double sobol_second(std::uint32_t i) {
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; i != 0; i >>= 1, v ^= v >> 1)
        if (i & 1u)
            r ^= v;
    return static_cast<double>(r) * 0x1.0p-32;
}

}  // namespace

Result<RenderResult> render_irradiance_maps(const scene::Scene& scene,
                                            const Integrator& integrator,
                                            const LightTracer* light_tracer,
                                            const RenderSettings& settings) {
    CAUSTICS_TRY(validate_settings(settings));
    const int res = scene.caustics.grid_resolution;
    const int threads = settings.threads > 0 ? settings.threads : default_thread_count();
    const RowRange rows = tile_rows(settings.tile, res);
    const std::size_t receivers = scene.receivers.size();
    const auto cells = static_cast<std::size_t>(res) * res;  // per receiver
    // Work items: one cell row of one receiver. Entry of cell (i, j) of receiver r:
    // r * cells + j * res + i (also its SampleRng stream).
    struct Row {
        std::size_t receiver;
        int j;
    };
    std::vector<Row> items;
    if (!light_tracer)
        for (std::size_t r = 0; r < receivers; ++r)
            for (int j = rows.first; j < rows.last; ++j)
                items.push_back(Row{r, j});
    RenderResult result;
    if (light_tracer)
        result.photons_per_pass =
            settings.photons_per_pass > 0 ? settings.photons_per_pass : cells * receivers;
    FilmAccumulator acc(cells * receivers, false);
    PassProgress progress(settings,
                          items.size() + photon_batch_count(light_tracer, result.photons_per_pass),
                          "irradiance map");
    std::vector<IntegratorStats> worker_stats(static_cast<std::size_t>(threads));
    const auto pass_body = [&](int pass) {
        parallel_for(items.size(), threads, [&](std::size_t k, int worker) {
            const Row& row = items[k];
            const geometry::Receiver& quad = scene.receivers[row.receiver].quad;
            IntegratorStats& st = worker_stats[static_cast<std::size_t>(worker)];
            for (int i = 0; i < res; ++i) {
                const std::size_t e = row.receiver * cells + static_cast<std::size_t>(row.j) * res + i;
                SampleRng rng(settings.seed, e, static_cast<std::uint64_t>(pass));
                double su, sv;
                if (settings.stratified_cells) {
                    // Cranley-Patterson rotation of the (0, 2)-sequence by a per-cell
                    // shift: every point is uniform in the cell (so the mean is
                    // unbiased for any pass count) and prefixes stay stratified.
                    SampleRng shift_rng(settings.seed, e, std::numeric_limits<std::uint64_t>::max());
                    const auto index = static_cast<std::uint32_t>(pass);
                    su = std::fmod(van_der_corput(index) + shift_rng.uniform(), 1.0);
                    sv = std::fmod(sobol_second(index) + shift_rng.uniform(), 1.0);
                } else {
                    su = rng.uniform();
                    sv = rng.uniform();
                }
                const Vec3 x = quad.point((i + su) / res, (row.j + sv) / res);
                const Spectrum e_x = integrator.caustic_irradiance(row.receiver, x, rng, &st);
                for (int c = 0; c < 3; ++c)
                    acc.pass[3 * e + c] = e_x[c];
            }
            progress.unit_done();
        });
        if (light_tracer) {
            // Cell flux / (N A_cell): the photon estimate of the cell's mean irradiance.
            const auto deposit = [&](const PhotonHit& hit,
                                     LightTraceStats&) -> std::optional<PhotonDeposit> {
                const geometry::Receiver& quad = scene.receivers[hit.receiver].quad;
                const geometry::CellIndex c = quad.cell_of_point(hit.point, res);
                if (c.j < rows.first || c.j >= rows.last)
                    return std::nullopt;
                const double cell_area = quad.area() / static_cast<double>(cells);
                return PhotonDeposit{hit.receiver * cells + static_cast<std::size_t>(c.j) * res + c.i,
                               hit.flux / cell_area};
            };
            photon_pass(*light_tracer, result.photons_per_pass, settings, pass, threads,
                        progress, &result.light, deposit, acc.pass, nullptr);
        }
        for (std::size_t r = 0; r < receivers; ++r)
            acc.fold(r * cells + static_cast<std::size_t>(rows.first) * res,
                     r * cells + static_cast<std::size_t>(rows.last) * res);
    };
    result.passes = run_passes(settings, pass_body, &result.seconds);
    progress.finish();
    for (const IntegratorStats& st : worker_stats)
        add_integrator_stats(&result.integrator, st);
    for (std::size_t r = 0; r < receivers; ++r)
        result.films.push_back(make_film(acc, r * cells, res, res, result.passes, rows, false));
    return result;
}

}  // namespace caustics::render
