// SPDX-License-Identifier: Apache-2.0
// The pass machinery of renderer_passes.h and render_image; render_irradiance_maps is in
// renderer_maps.cpp.
#include "client/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "client/render/renderer_passes.h"

namespace caustics::render {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

Result<void> validate_settings(const RenderSettings& s) {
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
    if (s.photons_per_pass > k_max_photons_per_pass)
        return fail(ErrorCode::invalid_argument,
                    "photons per pass " + std::to_string(s.photons_per_pass) +
                        " exceed the limit of " + std::to_string(k_max_photons_per_pass));
    return {};
}

PassProgress::PassProgress(const RenderSettings& s, std::size_t units_per_pass,
                           const char* what)
    : m_by_time(s.time_budget > 0.0),
      m_bar(std::string(what) + (m_by_time ? " (time budget)" : ""),
            m_by_time ? static_cast<std::size_t>(s.time_budget * 1000.0)
                      : units_per_pass * static_cast<std::size_t>(s.spp),
            s.progress),
      m_start(Clock::now()) {}

void PassProgress::unit_done() {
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

FilmResult make_film(const FilmAccumulator& acc, std::size_t offset, int w, int h,
                     int passes, RowRange rows, bool with_caustic) {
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

void add_integrator_stats(IntegratorStats* to, const IntegratorStats& from) {
    to->lookups += from.lookups;
    to->tuples_solved += from.tuples_solved;
    to->paths_found += from.paths_found;
    to->paths_visible += from.paths_visible;
    to->work_exceeded += from.work_exceeded;
}

std::size_t photon_batch_count(const LightTracer* lt, std::uint64_t photons) {
    if (!lt)
        return 0;
    std::size_t lights = 0;
    for (std::size_t l = 0; l < lt->light_count(); ++l)
        lights += lt->emits(l) ? 1 : 0;
    return lights * static_cast<std::size_t>((photons + k_photon_batch - 1) / k_photon_batch);
}

RowRange tile_rows(const TileSpec& tile, int rows) {
    const auto at = [&](int k) {
        return static_cast<int>(static_cast<long long>(k) * rows / tile.count);
    };
    return RowRange{at(tile.index), at(tile.index + 1)};
}

Result<RenderResult> render_image(const Camera& camera, const Integrator& integrator,
                                  const LightTracer* light_tracer,
                                  const RenderSettings& settings) {
    CAUSTICS_TRY(validate_settings(settings));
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
    const bool weighted = light_tracer && integrator.options().mode == RenderMode::automatic;
    if (weighted) {
        // Auto mode: the camera side weights its paths with this N (mis_weights.h).
        std::vector<double> omegas;
        for (std::size_t l = 0; l < light_tracer->point_light_count(); ++l)
            omegas.push_back(light_tracer->cone(l).solid_angle);
        const IntegratorOptions& io = integrator.options();
        if (io.mis.camera != &camera ||
            io.mis.photons_per_sr != photons_per_steradian(result.photons_per_pass, omegas))
            return fail(ErrorCode::invalid_argument,
                        "auto mode: the integrator's MIS options do not match the camera "
                        "and the " + std::to_string(result.photons_per_pass) +
                            " photons per pass of this render");
    }
    const std::size_t batches = photon_batch_count(light_tracer, result.photons_per_pass);
    FilmAccumulator acc(static_cast<std::size_t>(w) * h, true);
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
                                     LightTraceStats& st) -> std::optional<PhotonDeposit> {
                const std::optional<Splat> s = light_tracer->splat(hit, camera);
                if (!s || s->y < rows.first || s->y >= rows.last)
                    return std::nullopt;
                ++st.splatted;
                // Auto mode: the photon's MIS weight w_L (1 otherwise).
                const double weight = weighted ? integrator.photon_weight(hit) : 1.0;
                return PhotonDeposit{static_cast<std::size_t>(s->y) * w + s->x,
                                     s->value * weight};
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
        add_integrator_stats(&result.integrator, st);
    result.films.push_back(make_film(acc, 0, w, h, result.passes, rows, true));
    return result;
}

}  // namespace caustics::render
