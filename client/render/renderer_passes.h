// SPDX-License-Identifier: Apache-2.0
// The pass machinery shared by the two drivers of renderer.h: render_image (renderer.cpp)
// and render_irradiance_maps (renderer_maps.cpp). Settings checks, progress over passes,
// the film accumulator, the pass loop and the photon pass of lighttrace mode. Internal to
// client/render: only those two files include it.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "client/render/light_tracer.h"
#include "client/render/renderer.h"
#include "client/render/sample_rng.h"
#include "common/util/parallel.h"
#include "common/util/progress.h"

namespace caustics::render {

// Returns success for usable settings; invalid_argument (spp < 1, a negative or
// non-finite budget, a bad tile, tile_size < 1) otherwise.
Result<void> validate_settings(const RenderSettings& s);

// Progress over passes: units of work per pass when the pass count is known, else
// milliseconds of the time budget (the ETA is then the budget left).
class PassProgress {
public:
    // A bar labelled `what` (drawn only when s.progress) over s.spp passes of
    // `units_per_pass` units, or over the time budget when there is one.
    PassProgress(const RenderSettings& s, std::size_t units_per_pass, const char* what);

    // Marks one unit of work done (thread-safe).
    void unit_done();
    // Draws the final state.
    void finish() { m_bar.finish(); }

private:
    bool m_by_time;
    ProgressBar m_bar;
    std::chrono::steady_clock::time_point m_start;
    std::atomic<long> m_reported_ms{0};
};

// Per-entry sums over passes of the pass values v (3 channels): mean = S / P and the
// variance of the mean (S2 - S^2 / P) / (P (P - 1)).
struct FilmAccumulator {
    explicit FilmAccumulator(std::size_t entries, bool with_caustic)
        : sum(entries * 3, 0.0), sum2(entries * 3, 0.0), pass(entries * 3, 0.0),
          caustic_sum(with_caustic ? entries * 3 : 0, 0.0),
          caustic_pass(with_caustic ? entries * 3 : 0, 0.0) {}

    // Adds the pass buffers of entries [first, last) to the sums and clears them.
    void fold(std::size_t first, std::size_t last) {
        for (std::size_t k = 3 * first; k < 3 * last; ++k) {
            sum[k] += pass[k];
            sum2[k] += pass[k] * pass[k];
            pass[k] = 0.0;
        }
        for (std::size_t k = 3 * first; k < 3 * last && !caustic_sum.empty(); ++k) {
            caustic_sum[k] += caustic_pass[k];
            caustic_pass[k] = 0.0;
        }
    }

    std::vector<double> sum, sum2, pass, caustic_sum, caustic_pass;
};

// Returns entries [offset, offset + w * h) of the accumulator as mean and variance images
// (and the caustic AOV when `with_caustic`), averaged over `passes`.
FilmResult make_film(const FilmAccumulator& acc, std::size_t offset, int w, int h,
                     int passes, RowRange rows, bool with_caustic);

// Runs passes until settings.spp or the time budget: a new pass starts only if the mean
// pass time so far says it ends within the budget (the first always runs). Returns the
// passes done and sets *seconds to their wall time.
int run_passes(const RenderSettings& s, const std::function<void(int)>& pass_body,
               double* seconds);

// Adds the counters of `from` to `to`.
void add_integrator_stats(IntegratorStats* to, const IntegratorStats& from);

// Returns the work items of a photon pass: batches per light with a covered chain (0
// without a light tracer).
std::size_t photon_batch_count(const LightTracer* lt, std::uint64_t photons);

// A deposit of one photon: into entry `index` of the pass buffer.
struct PhotonDeposit {
    std::size_t index = 0;
    Spectrum value{0.0};
};

// Photon batches traced at once (1024 x k_photon_batch = 4M photons): the deposits of one
// chunk are held until it is added in, so a pass needs at most ~128 MiB of deposits
// (32 bytes each) whatever the photon count (--photons).
inline constexpr std::uint64_t k_photon_chunk = 1024;

// Traces one lighttrace pass: `photons` per light with a covered chain, in batches of
// k_photon_batch on all threads; `deposit` maps a landed photon to an entry (or
// nullopt), and the deposits are added to `buffer` (3 per entry) in batch order. The
// batches run in chunks of k_photon_chunk (memory bounded; the order, and so the image,
// does not depend on the chunking or the threads).
template <typename DepositFn>
void photon_pass(const LightTracer& lt, std::uint64_t photons,
                 const RenderSettings& s, int pass, int threads, PassProgress& progress,
                 LightTraceStats* stats, DepositFn&& deposit, std::vector<double>& buffer,
                 std::vector<double>* second_buffer) {
    std::vector<std::size_t> lights;  // the lights with a covered chain
    for (std::size_t l = 0; l < lt.light_count(); ++l)
        if (lt.emits(l))
            lights.push_back(l);
    const std::uint64_t per_light = (photons + k_photon_batch - 1) / k_photon_batch;
    const std::uint64_t total = per_light * lights.size();
    std::vector<std::vector<PhotonDeposit>> out;
    std::vector<LightTraceStats> worker_stats(static_cast<std::size_t>(threads));
    for (std::uint64_t first = 0; first < total; first += k_photon_chunk) {
        const std::uint64_t count = std::min(k_photon_chunk, total - first);
        out.assign(static_cast<std::size_t>(count), {});
        parallel_for(static_cast<std::size_t>(count), threads, [&](std::size_t k, int w) {
            const std::uint64_t batch = first + k;
            const std::size_t light = lights[static_cast<std::size_t>(batch / per_light)];
            const std::uint64_t index = batch % per_light;
            SampleRng rng(s.seed ^ k_photon_domain, (std::uint64_t{light} << 32) | index,
                          static_cast<std::uint64_t>(pass));
            const std::uint64_t begin = index * k_photon_batch;
            const std::uint64_t end = std::min(photons, begin + k_photon_batch);
            LightTraceStats& st = worker_stats[static_cast<std::size_t>(w)];
            for (std::uint64_t p = begin; p < end; ++p)
                if (const auto hit = lt.trace_photon(light, photons, rng, &st))
                    if (const std::optional<PhotonDeposit> d = deposit(*hit, st))
                        out[k].push_back(*d);
            progress.unit_done();
        });
        for (const auto& batch : out)
            for (const PhotonDeposit& d : batch)
                for (int c = 0; c < 3; ++c) {
                    buffer[3 * d.index + static_cast<std::size_t>(c)] += d.value[c];
                    if (second_buffer)
                        (*second_buffer)[3 * d.index + static_cast<std::size_t>(c)] +=
                            d.value[c];
                }
    }
    for (const LightTraceStats& st : worker_stats) {
        stats->emitted += st.emitted;
        stats->landed += st.landed;
        stats->splatted += st.splatted;
    }
}

}  // namespace caustics::render
