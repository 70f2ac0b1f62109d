// SPDX-License-Identifier: Apache-2.0
// CausticEstimator: the table-driven caustic irradiance estimate at a receiver point
// (ALGORITHM-render §4, §5, §6), the part of the Integrator that reads the tables:
//   E(x) = sum_{tables of the receiver} sum_{T selected} sum_{paths j in T} F_j I E_j / P_T
// Cell lookup as the bounder splats: (u, v) = Receiver::uv_of(x), cell_of(uv, res).
// One-bounce tuples T are triangles (solve::solve_paths); two-bounce tuples are ordered
// pairs (T1 light side, T2 receiver side; ALGORITHM-two-bounce §6) solved by
// solve::solve_two_vertex_paths, every admissible path of the pair (not a stochastic
// seed), with F_j the product of both vertices' factors and all three segments'
// visibility (caustic_pairs.cpp).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "client/render/integrator.h"
#include "client/render/mis_weights.h"

namespace caustics::render {

// Which side of a receiver the caustic light must arrive on: the normal's side, the
// other one, or both (the sum; two-sided receivers queried without a viewer).
enum class ReceiverSide { front, back, both };

// The camera side's MIS inputs at one receiver point (automatic mode, depth 0):
// p_cam(x), the heuristic and N / Omega per light (mis_weights.h).
struct BoundedMis {
    MisHeuristic heuristic = MisHeuristic::balance;
    double camera_density = 0.0;
    const std::vector<double>* photons_per_sr = nullptr;
};

class CausticEstimator {
public:
    // Prepares the tables (already checked by Integrator::create: valid light, receiver,
    // one-bounce chain, tuple objects of the chain's material). Cell samplers are built
    // lazily on first use of a cell (thread-safe). References must outlive the object.
    CausticEstimator(const scene::Scene& scene, const EmbreeScene& embree,
                     std::span<const table::Table> tables, const IntegratorOptions& options);
    CausticEstimator(CausticEstimator&&) noexcept = default;
    ~CausticEstimator();

    // Returns the caustic irradiance (W/m^2 per channel) at x on receiver `receiver`
    // arriving on `side`, summed over its tables; 0 for x outside the quad or a receiver
    // without tables. Thread-safe. Draws one uniform per bin from rng (bounded mode).
    // With `mis`, each path's contribution is weighted by w_B = mis_weight(p_cam P_T,
    // N q E_j / Omega) (automatic mode; null: weight 1).
    Spectrum irradiance(std::size_t receiver, const Vec3& x, ReceiverSide side,
                        SampleRng& rng, IntegratorStats* stats,
                        const BoundedMis* mis = nullptr) const;

    using Vertex = TupleVertex;
    // The tuple of chain `chain` of light `light` with vertices `vertices` (one per
    // letter of the chain, from the light) in the cell of x on `receiver`: its table and
    // selection probability P_T (0 when no table of that chain covers it, the tuple is not
    // listed there, has B = 0 or x lies outside the quad). Used by the photon side of
    // automatic mode.
    struct TupleProbability {
        std::size_t table = 0;
        double probability = 0.0;
    };
    TupleProbability tuple_probability(std::size_t light, std::size_t receiver,
                                       scene::Chain chain, std::span<const Vertex> vertices,
                                       const Vec3& x) const;

    // Returns the contribution sum_j F_j I E_j of one tuple (P = 1) at x: every admissible
    // path of table `table_index`'s triangle `tuple` (two-bounce tables: of the ordered
    // pair (tuple, tuple2)), with visibility and side rule.
    Spectrum tuple_contribution(std::size_t table_index, std::uint32_t tuple, const Vec3& x,
                                ReceiverSide side, IntegratorStats* stats,
                                std::uint32_t tuple2 = table::k_no_tuple) const;

    // Returns the number of cell samplers built so far (for statistics and tests).
    std::size_t samplers_built() const;

private:
    struct Prepared {
        const table::Table* table = nullptr;
        Vec3 light{0.0};
        Spectrum intensity{0.0};
        std::size_t light_index = 0;
        solve::Event event = solve::Event::reflection;  // one-bounce; two-bounce: vertex 1
        bool two_bounce = false;
        solve::Event event2 = solve::Event::reflection;  // two-bounce: vertex 2
        // One slot per cell (c = j * res + i), null until first use; owned here.
        std::unique_ptr<std::atomic<const table::CellSampler*>[]> samplers;
    };

    const table::CellSampler& sampler(const Prepared& p, std::uint32_t i,
                                      std::uint32_t j) const;
    // tuple_contribution, recording the solver call in m_options.solve_recorder when
    // `record` (the lookup was claimed by the recorder; one-bounce solves only).
    // With `mis`, each path is weighted by w_B for selection probability `probability`.
    Spectrum contribution(std::size_t table_index, std::uint32_t tuple, std::uint32_t tuple2,
                          const Vec3& x, ReceiverSide side, IntegratorStats* stats,
                          bool record, const BoundedMis* mis = nullptr,
                          double probability = 1.0) const;
    // The same for a two-bounce pair (caustic_pairs.cpp).
    Spectrum pair_contribution(std::size_t table_index, std::uint32_t tuple,
                               std::uint32_t tuple2, const Vec3& x, ReceiverSide side,
                               IntegratorStats* stats, const BoundedMis* mis,
                               double probability) const;
    // The cell sampler of x's cell (cached, or built into *local).
    const table::CellSampler& sampler_for(const Prepared& p, std::uint32_t i,
                                          std::uint32_t j,
                                          std::optional<table::CellSampler>* local) const;

    const scene::Scene* m_scene;
    const EmbreeScene* m_embree;
    IntegratorOptions m_options;
    std::vector<Prepared> m_tables;
    std::vector<std::vector<std::size_t>> m_by_receiver;  // table indices per receiver
    std::unique_ptr<std::atomic<std::size_t>> m_built;
};

// Relative epsilon of shadow segments (EmbreeScene::occluded): both ends exclude
// max(1e-6 * max(1, |coordinate|), 64 float ulps).
inline constexpr double k_shadow_epsilon = 1e-6;


}  // namespace caustics::render
