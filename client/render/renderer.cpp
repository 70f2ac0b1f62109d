// SPDX-License-Identifier: Apache-2.0
#include "client/render/renderer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "common/util/parallel.h"
#include "common/util/progress.h"

namespace caustics::render {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

Result<void> validate(const RenderSettings& s) {
    if (s.spp < 1)
        return fail(ErrorCode::invalid_argument, "spp must be >= 1, got " + std::to_string(s.spp));
    if (!(s.time_budget >= 0.0) || !std::isfinite(s.time_budget))
        return fail(ErrorCode::invalid_argument, "the time budget must be >= 0 seconds");
    if (s.tile.count < 1 || s.tile.index < 0 || s.tile.index >= s.tile.count)
        return fail(ErrorCode::invalid_argument,
                    "tile " + std::to_string(s.tile.index) + "/" +
                        std::to_string(s.tile.count) + ": need 0 <= I < N");
    if (s.tile_size < 1)
        return fail(ErrorCode::invalid_argument, "tile_size must be >= 1");
    return {};
}

// Progress over passes: units of work per pass when the pass count is known, else
// milliseconds of the time budget (the ETA is then the budget left).
class PassProgress {
public:
    PassProgress(const RenderSettings& s, std::size_t units_per_pass, const char* what)
        : m_by_time(s.time_budget > 0.0),
          m_bar(std::string(what) + (m_by_time ? " (time budget)" : ""),
                m_by_time ? static_cast<std::size_t>(s.time_budget * 1000.0)
                          : units_per_pass * static_cast<std::size_t>(s.spp),
                s.progress),
          m_start(Clock::now()) {}

    // Marks one unit of work done (thread-safe).
    void unit_done() {
        if (!m_by_time) {
            m_bar.advance();
            return;
        }
        const auto now_ms = static_cast<long>(seconds_since(m_start) * 1000.0);
        long prev = m_reported_ms.load();
        while (now_ms > prev && !m_reported_ms.compare_exchange_weak(prev, now_ms)) {
        }
        if (now_ms > prev)
            m_bar.advance(static_cast<std::size_t>(now_ms - prev));
    }
    void finish() { m_bar.finish(); }

private:
    bool m_by_time;
    ProgressBar m_bar;
    Clock::time_point m_start;
    std::atomic<long> m_reported_ms{0};
};

// Per-entry sums over passes of the pass values v (3 channels): mean = S / P and the
// variance of the mean (S2 - S^2 / P) / (P (P - 1)).
struct Accumulator {
    explicit Accumulator(std::size_t entries, bool with_caustic)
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

// Writes entries [offset, offset + w * h) of the accumulator as mean and variance images.
FilmResult make_film(const Accumulator& acc, std::size_t offset, int w, int h, int passes,
                     RowRange rows, bool with_caustic) {
    FilmResult film;
    film.mean = image::Image::zeros(w, h);
    film.variance = image::Image::zeros(w, h);
    if (with_caustic)
        film.caustic = image::Image::zeros(w, h);
    film.rows = rows;
    const double p = passes;
    for (std::size_t k = 0; k < film.mean.rgb.size(); ++k) {
        const std::size_t a = 3 * offset + k;
        const double mean = acc.sum[a] / p;
        film.mean.rgb[k] = static_cast<float>(mean);
        if (passes > 1) {
            const double s2 = std::max(0.0, (acc.sum2[a] - acc.sum[a] * mean) / (p - 1.0));
            film.variance.rgb[k] = static_cast<float>(s2 / p);
        }
        if (with_caustic)
            film.caustic.rgb[k] = static_cast<float>(acc.caustic_sum[a] / p);
    }
    return film;
}

// Runs passes until settings.spp or the time budget: a new pass starts only if the mean
// pass time so far says it ends within the budget (the first always runs). Returns the
// passes done.
int run_passes(const RenderSettings& s, const std::function<void(int)>& pass_body,
               double* seconds) {
    const auto start = Clock::now();
    int passes = 0;
    while (passes < s.spp) {
        const double elapsed = seconds_since(start);
        if (s.time_budget > 0.0 && passes > 0 &&
            elapsed + elapsed / passes > s.time_budget)
            break;
        pass_body(passes);
        ++passes;
    }
    *seconds = seconds_since(start);
    return passes;
}

// A deposit of one photon: into entry `index` of the pass buffer.
struct Deposit {
    std::size_t index = 0;
    Spectrum value{0.0};
};

// Traces one lighttrace pass: `photons` per light with a covered chain, in batches of
// k_photon_batch on all threads; `deposit` maps a landed photon to an entry (or
// nullopt), and the deposits are added to `buffer` (3 per entry) in batch order.
template <typename DepositFn>
void photon_pass(const LightTracer& lt, std::uint64_t photons,
                 const RenderSettings& s, int pass, int threads, PassProgress& progress,
                 LightTraceStats* stats, DepositFn&& deposit, std::vector<double>& buffer,
                 std::vector<double>* second_buffer) {
    struct Batch {
        std::size_t light;
        std::uint64_t index;
    };
    std::vector<Batch> batches;
    const std::uint64_t per_light = (photons + k_photon_batch - 1) / k_photon_batch;
    for (std::size_t l = 0; l < lt.light_count(); ++l)
        if (lt.cone(l).solid_angle > 0.0)
            for (std::uint64_t b = 0; b < per_light; ++b)
                batches.push_back(Batch{l, b});
    std::vector<std::vector<Deposit>> out(batches.size());
    std::vector<LightTraceStats> worker_stats(static_cast<std::size_t>(threads));
    parallel_for(batches.size(), threads, [&](std::size_t k, int w) {
        const Batch& b = batches[k];
        SampleRng rng(s.seed ^ k_photon_domain, (std::uint64_t{b.light} << 32) | b.index,
                      static_cast<std::uint64_t>(pass));
        const std::uint64_t begin = b.index * k_photon_batch;
        const std::uint64_t end = std::min(photons, begin + k_photon_batch);
        LightTraceStats& st = worker_stats[static_cast<std::size_t>(w)];
        for (std::uint64_t p = begin; p < end; ++p)
            if (const auto hit = lt.trace_photon(b.light, photons, rng, &st))
                if (const std::optional<Deposit> d = deposit(*hit, st))
                    out[k].push_back(*d);
        progress.unit_done();
    });
    for (const auto& batch : out)
        for (const Deposit& d : batch)
            for (int c = 0; c < 3; ++c) {
                buffer[3 * d.index + static_cast<std::size_t>(c)] += d.value[c];
                if (second_buffer)
                    (*second_buffer)[3 * d.index + static_cast<std::size_t>(c)] += d.value[c];
            }
    for (const LightTraceStats& st : worker_stats) {
        stats->emitted += st.emitted;
        stats->landed += st.landed;
        stats->splatted += st.splatted;
    }
}

void add_stats(IntegratorStats* to, const IntegratorStats& from) {
    to->lookups += from.lookups;
    to->tuples_solved += from.tuples_solved;
    to->paths_found += from.paths_found;
    to->paths_visible += from.paths_visible;
    to->work_exceeded += from.work_exceeded;
}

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

// Returns the work items of a photon pass: batches per light with a covered chain.
std::size_t photon_batch_count(const LightTracer* lt, std::uint64_t photons) {
    if (!lt)
        return 0;
    std::size_t lights = 0;
    for (std::size_t l = 0; l < lt->light_count(); ++l)
        lights += lt->cone(l).solid_angle > 0.0 ? 1 : 0;
    return lights * static_cast<std::size_t>((photons + k_photon_batch - 1) / k_photon_batch);
}

}  // namespace

RowRange tile_rows(const TileSpec& tile, int rows) {
    const auto at = [&](int k) {
        return static_cast<int>(static_cast<long long>(k) * rows / tile.count);
    };
    return RowRange{at(tile.index), at(tile.index + 1)};
}

Result<RenderResult> render_image(const Camera& camera, const Integrator& integrator,
                                  const LightTracer* light_tracer,
                                  const RenderSettings& settings) {
    CAUSTICS_TRY(validate(settings));
    const int w = camera.width(), h = camera.height();
    const int threads = settings.threads > 0 ? settings.threads : default_thread_count();
    const RowRange rows = tile_rows(settings.tile, h);
    const int ts = settings.tile_size;
    struct Tile {
        int x0, y0, x1, y1;
    };
    std::vector<Tile> tiles;
    for (int y = rows.first; y < rows.last; y += ts)
        for (int x = 0; x < w; x += ts)
            tiles.push_back(Tile{x, y, std::min(w, x + ts), std::min(rows.last, y + ts)});
    RenderResult result;
    if (light_tracer)
        result.photons_per_pass = settings.photons_per_pass > 0
                                      ? settings.photons_per_pass
                                      : static_cast<std::uint64_t>(w) * h;
    const std::size_t batches = photon_batch_count(light_tracer, result.photons_per_pass);
    Accumulator acc(static_cast<std::size_t>(w) * h, true);
    PassProgress progress(settings, tiles.size() + batches, "render");
    std::vector<IntegratorStats> worker_stats(static_cast<std::size_t>(threads));
    const auto pass_body = [&](int pass) {
        parallel_for(tiles.size(), threads, [&](std::size_t k, int worker) {
            const Tile& t = tiles[k];
            IntegratorStats& st = worker_stats[static_cast<std::size_t>(worker)];
            for (int y = t.y0; y < t.y1; ++y)
                for (int x = t.x0; x < t.x1; ++x) {
                    const auto p = static_cast<std::size_t>(y) * w + x;
                    SampleRng rng(settings.seed, p, static_cast<std::uint64_t>(pass));
                    const double sx = rng.uniform(), sy = rng.uniform();
                    const RadianceSample r =
                        integrator.radiance(camera.generate_ray(x, y, sx, sy), rng, &st);
                    for (int c = 0; c < 3; ++c) {
                        acc.pass[3 * p + c] = r.total[c];
                        acc.caustic_pass[3 * p + c] = r.caustic[c];
                    }
                }
            progress.unit_done();
        });
        if (light_tracer) {
            const auto deposit = [&](const PhotonHit& hit,
                                     LightTraceStats& st) -> std::optional<Deposit> {
                const std::optional<Splat> s = light_tracer->splat(hit, camera);
                if (!s || s->y < rows.first || s->y >= rows.last)
                    return std::nullopt;
                ++st.splatted;
                return Deposit{static_cast<std::size_t>(s->y) * w + s->x, s->value};
            };
            photon_pass(*light_tracer, result.photons_per_pass, settings, pass, threads,
                        progress, &result.light, deposit, acc.pass, &acc.caustic_pass);
        }
        acc.fold(static_cast<std::size_t>(rows.first) * w,
                 static_cast<std::size_t>(rows.last) * w);
    };
    result.passes = run_passes(settings, pass_body, &result.seconds);
    progress.finish();
    for (const IntegratorStats& st : worker_stats)
        add_stats(&result.integrator, st);
    result.films.push_back(make_film(acc, 0, w, h, result.passes, rows, true));
    return result;
}

Result<RenderResult> render_irradiance_maps(const scene::Scene& scene,
                                            const Integrator& integrator,
                                            const LightTracer* light_tracer,
                                            const RenderSettings& settings) {
    CAUSTICS_TRY(validate(settings));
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
    Accumulator acc(cells * receivers, false);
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
                                     LightTraceStats&) -> std::optional<Deposit> {
                const geometry::Receiver& quad = scene.receivers[hit.receiver].quad;
                const geometry::CellIndex c = quad.cell_of_point(hit.point, res);
                if (c.j < rows.first || c.j >= rows.last)
                    return std::nullopt;
                const double cell_area = quad.area() / static_cast<double>(cells);
                return Deposit{hit.receiver * cells + static_cast<std::size_t>(c.j) * res + c.i,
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
        add_stats(&result.integrator, st);
    for (std::size_t r = 0; r < receivers; ++r)
        result.films.push_back(make_film(acc, r * cells, res, res, result.passes, rows, false));
    return result;
}

}  // namespace caustics::render
