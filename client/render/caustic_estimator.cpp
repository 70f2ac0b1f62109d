// SPDX-License-Identifier: Apache-2.0
#include "client/render/caustic_estimator.h"

#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include "client/render/path_terms.h"
#include "client/render/solve_recorder.h"

namespace caustics::render {
namespace {

// The event of a chain letter: R reflects (conductors), T refracts (dielectrics).
solve::Event event_of_letter(char letter) {
    return letter == 'R' ? solve::Event::reflection : solve::Event::refraction;
}

}  // namespace

CausticEstimator::CausticEstimator(const scene::Scene& scene, const EmbreeScene& embree,
                                   std::span<const table::Table> tables,
                                   const IntegratorOptions& options)
    : m_scene(&scene),
      m_embree(&embree),
      m_options(options),
      m_by_receiver(scene.receivers.size()),
      m_built(std::make_unique<std::atomic<std::size_t>>(0)) {
    m_tables.reserve(tables.size());
    for (std::size_t k = 0; k < tables.size(); ++k) {
        const table::Table& t = tables[k];
        const scene::PointLight& light = scene.lights[t.header().light];
        Prepared p;
        p.table = &t;
        p.light = light.position;
        p.intensity = light.intensity;
        p.light_index = t.header().light;
        const std::string_view name = scene::chain_name(t.chain());
        p.event = event_of_letter(name[0]);
        p.two_bounce = t.two_bounce();
        if (p.two_bounce)
            p.event2 = event_of_letter(name[1]);
        const std::size_t cells = static_cast<std::size_t>(t.res()) * t.res();
        p.samplers = std::make_unique<std::atomic<const table::CellSampler*>[]>(cells);
        for (std::size_t c = 0; c < cells; ++c)
            p.samplers[c].store(nullptr, std::memory_order_relaxed);
        m_tables.push_back(std::move(p));
        m_by_receiver[t.header().receiver].push_back(k);
    }
}

CausticEstimator::~CausticEstimator() {
    for (Prepared& p : m_tables) {
        if (!p.samplers)
            continue;
        const std::size_t cells = static_cast<std::size_t>(p.table->res()) * p.table->res();
        for (std::size_t c = 0; c < cells; ++c)
            delete p.samplers[c].load(std::memory_order_acquire);
    }
}

std::size_t CausticEstimator::samplers_built() const {
    return m_built->load(std::memory_order_relaxed);
}

const table::CellSampler& CausticEstimator::sampler(const Prepared& p, std::uint32_t i,
                                                    std::uint32_t j) const {
    std::atomic<const table::CellSampler*>& slot =
        p.samplers[static_cast<std::size_t>(j) * p.table->res() + i];
    if (const table::CellSampler* s = slot.load(std::memory_order_acquire))
        return *s;
    // First use: build, publish with a CAS; a thread that loses the race frees its copy.
    auto fresh = std::make_unique<table::CellSampler>(p.table->cell(i, j), m_options.gamma);
    const table::CellSampler* expected = nullptr;
    if (slot.compare_exchange_strong(expected, fresh.get(), std::memory_order_acq_rel,
                                     std::memory_order_acquire)) {
        m_built->fetch_add(1, std::memory_order_relaxed);
        return *fresh.release();
    }
    return *expected;
}

namespace {

bool is_finite(double v) { return std::isfinite(v); }

}  // namespace

Spectrum CausticEstimator::tuple_contribution(std::size_t table_index, std::uint32_t tuple,
                                              const Vec3& x, ReceiverSide side,
                                              IntegratorStats* stats,
                                              std::uint32_t tuple2) const {
    return contribution(table_index, tuple, tuple2, x, side, stats, false);
}

Spectrum CausticEstimator::contribution(std::size_t table_index, std::uint32_t tuple,
                                        std::uint32_t tuple2, const Vec3& x,
                                        ReceiverSide side, IntegratorStats* stats,
                                        bool record, const BoundedMis* mis,
                                        double probability) const {
    const Prepared& p = m_tables[table_index];
    if (p.two_bounce)
        return pair_contribution(table_index, tuple, tuple2, x, side, stats, mis, probability);
    const table::TableHeader& h = p.table->header();
    const table::TupleRef ref = h.tuples.decode(tuple);
    const geometry::Mesh& mesh = m_scene->mesh_of(ref.object);
    if (mesh.is_degenerate(ref.triangle))
        return Spectrum(0.0);
    const scene::Material& mat = m_scene->material_of(ref.object);
    const Vec3 n_r = m_scene->receivers[h.receiver].quad.normal();
    solve::SolveOptions opt = m_options.solve;
    opt.receiver_normal = n_r;  // E_j per unit area of the receiver plane (§6.3)
    const bounds::SpecularTriangle tri = bounds::specular_triangle_of(mesh, ref.triangle);
    if (record)
        m_options.solve_recorder->record({tri, p.light, x, n_r, p.event, mat.ior});
    const solve::SolveResult solved =
        solve::solve_paths_with_stats(tri, p.light, x, p.event, mat.ior, opt);
    if (stats) {
        ++stats->tuples_solved;
        stats->paths_found += solved.paths.size();
        stats->work_exceeded += solved.stats.work_exceeded ? 1 : 0;
    }
    Spectrum sum(0.0);
    for (const solve::SpecularPath& path : solved.paths) {
        if (!arrives_on(side, path.x1, x, n_r))
            continue;  // one-sided receiver: light from behind is not received
        if (m_embree->occluded(p.light, path.x1, k_shadow_epsilon) ||
            m_embree->occluded(path.x1, x, k_shadow_epsilon))
            continue;
        if (stats)
            ++stats->paths_visible;
        if (!is_finite(path.irradiance)) {
            // +inf only exactly on a fold (dA2 = 0), a zero-measure set of receiver
            // points: dropping it leaves every area integral (pixel, cell) unchanged.
            if (stats)
                ++stats->nonfinite;
            continue;
        }
        const Spectrum f = path_fresnel(path, p.event, mat);
        double weight = 1.0;
        if (mis) {
            // w_B = h(p_cam P_T, N q E_j / Omega), q = 1 - F for T (the photon's branch
            // probability), 1 for R (mis_weights.h).
            const double q = p.event == solve::Event::reflection ? 1.0 : f[0];
            weight = bounded_path_weight(mis->heuristic, mis->camera_density, probability,
                                         (*mis->photons_per_sr)[p.light_index], q,
                                         path.irradiance);
        }
        sum += f * p.intensity * (path.irradiance * weight);
    }
    return sum;
}

Spectrum CausticEstimator::irradiance(std::size_t receiver, const Vec3& x,
                                      ReceiverSide side, SampleRng& rng,
                                      IntegratorStats* stats, const BoundedMis* mis) const {
    if (receiver >= m_by_receiver.size() || m_by_receiver[receiver].empty())
        return Spectrum(0.0);
    const geometry::Receiver& quad = m_scene->receivers[receiver].quad;
    const Vec2 uv = quad.uv_of(x);
    if (!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0))
        return Spectrum(0.0);
    // Scratch buffers reused per thread (no allocation per lookup in steady state).
    thread_local std::vector<double> uniforms;
    thread_local std::vector<table::Selected> selected;
    Spectrum sum(0.0);
    for (const std::size_t k : m_by_receiver[receiver]) {
        const Prepared& p = m_tables[k];
        const int res = static_cast<int>(p.table->res());
        const geometry::CellIndex c = geometry::cell_of(uv, res);
        const auto ci = static_cast<std::uint32_t>(c.i), cj = static_cast<std::uint32_t>(c.j);
        if (stats)
            ++stats->lookups;
        const bool record = m_options.solve_recorder && m_options.solve_recorder->begin_lookup();
        if (m_options.mode == RenderMode::enumerate ||
            m_options.mode == RenderMode::lighttrace) {
            // Enumerate: every listed tuple with P = 1; B = 0 entries carry no light
            // (the bound is conservative), as in bounded mode where their P is 0.
            const table::CellView cell = p.table->cell(ci, cj);
            for (std::size_t e = 0; e < cell.size(); ++e)
                if (const table::TableEntry entry = cell[e]; entry.bound > 0.0f)
                    sum += contribution(k, entry.tuple, entry.tuple2, x, side, stats, record);
            continue;
        }
        std::optional<table::CellSampler> local;
        const table::CellSampler& s = sampler_for(p, ci, cj, &local);
        if (s.bin_count() == 0)
            continue;
        uniforms.resize(s.bin_count());
        for (double& u : uniforms)
            u = rng.uniform();
        selected.clear();
        s.draw(uniforms.data(), &selected);
        // Horvitz-Thompson: each selected tuple's contribution divided by its P_T (§4.3).
        for (const table::Selected& sel : selected)
            sum += contribution(k, sel.tuple, sel.tuple2, x, side, stats, record, mis,
                                sel.probability) /
                   sel.probability;
    }
    return sum;
}

const table::CellSampler& CausticEstimator::sampler_for(
    const Prepared& p, std::uint32_t i, std::uint32_t j,
    std::optional<table::CellSampler>* local) const {
    if (m_options.cache_cell_samplers)
        return sampler(p, i, j);
    local->emplace(p.table->cell(i, j), m_options.gamma);
    return **local;
}

CausticEstimator::TupleProbability CausticEstimator::tuple_probability(
    std::size_t light, std::size_t receiver, scene::Chain chain,
    std::span<const Vertex> vertices, const Vec3& x) const {
    TupleProbability out;
    if (receiver >= m_by_receiver.size() || vertices.size() != (table::is_two_bounce(chain) ? 2u : 1u))
        return out;
    const Vec2 uv = m_scene->receivers[receiver].quad.uv_of(x);
    if (!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0))
        return out;
    for (const std::size_t k : m_by_receiver[receiver]) {
        const Prepared& p = m_tables[k];
        // At most one table per (light, receiver, chain) (Integrator::create): a T and a
        // TT table share the glass objects, so the chain decides, not the tuple space.
        if (p.light_index != light || p.table->chain() != chain)
            continue;
        const table::TupleSpace& space = p.table->header().tuples;
        const std::optional<std::uint32_t> id =
            space.try_encode(vertices[0].object, vertices[0].triangle);
        std::optional<std::uint32_t> id2 = table::k_no_tuple;
        if (vertices.size() == 2)
            id2 = space.try_encode(vertices[1].object, vertices[1].triangle);
        if (!id || !id2)
            return out;  // not in the chain's tuple space: never sampled (P = 0)
        out.table = k;
        const geometry::CellIndex c = geometry::cell_of(uv, static_cast<int>(p.table->res()));
        const auto ci = static_cast<std::uint32_t>(c.i), cj = static_cast<std::uint32_t>(c.j);
        const table::CellView cell = p.table->cell(ci, cj);
        for (std::size_t e = 0; e < cell.size(); ++e) {
            const table::TableEntry entry = cell[e];
            if (entry.tuple != *id || entry.tuple2 != *id2)
                continue;
            if (m_options.mode == RenderMode::enumerate || m_options.mode == RenderMode::lighttrace) {
                out.probability = entry.bound > 0.0f ? 1.0 : 0.0;
                return out;
            }
            std::optional<table::CellSampler> local;
            out.probability = sampler_for(p, ci, cj, &local).probability(e);
            return out;
        }
        return out;  // not listed: the bounded side never samples it (P = 0)
    }
    return out;
}

}  // namespace caustics::render
