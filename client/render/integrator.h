// SPDX-License-Identifier: Apache-2.0
// The camera-side integrator (ALGORITHM-render §2, DESIGN.md §6): camera paths through
// specular surfaces to the first diffuse hit, direct light from point lights with shadow
// rays, and there the caustic estimator over the precomputed tables (§4):
//   E_caustic(x) = sum_{lights, chains} sum_{T selected} sum_{paths j in T} F_j I E_j / P_T
// with P_T = min(gamma B_T, 1) drawn by table::CellSampler (P = 1 in enumerate mode),
// E_j = solve::SpecularPath::irradiance (unit intensity, no Fresnel), F_j the conductor
// Fresnel (complex IOR, per channel) or dielectric transmittance 1 - F (path_irradiance
// is a flux ratio, so no eta^2 factor), and both segments' visibility. Two-bounce tuples
// are ordered triangle pairs: E_j from solve::solve_two_vertex_paths, F_j the product of
// both vertices' factors, visibility of all three segments (caustic_pairs.cpp).
//
// Conventions shared with the light tracer (so that all modes estimate the same image):
//  - Caustics are estimated on receivers only (the quads with tables); other diffuse
//    surfaces get direct light only.
//  - A diffuse surface scatters f = albedo / pi between directions on its front side (the
//    side its normal points to), or on the same side when two-sided; else 0.
//  - Only the chains the tables cover carry caustic light (the scene's effects).
//  - Specular vertices on camera paths: conductors reflect with Fresnel per channel,
//    one-sided like the solver's R paths (the camera on the shading-normal side, the
//    reflected ray on the geometric side that normal is on; else the path ends black);
//    dielectrics reflect or refract, chosen with probability F; radiance through a
//    refraction is scaled by (1 - F) / eta^2 with eta = n_transmitted / n_incident
//    along the camera ray (pbrt-v4's etap; radiance / n^2 is invariant, so a camera in
//    air looking into glass sees (1 - F) / 1.5^2 of the radiance inside). Light
//    transport (caustic tables, light tracer) carries flux: (1 - F), no eta^2.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "client/render/bsdf.h"
#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/light_tracer.h"
#include "client/render/mis_weights.h"
#include "client/render/sample_rng.h"
#include "common/scene/scene.h"
#include "common/solve/specular_solve.h"
#include "common/solve/two_vertex_solve.h"
#include "common/table/cell_sampler.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::render {

// automatic is `--mode auto` (the name `auto` is a C++ keyword).
enum class RenderMode { bounded, enumerate, lighttrace, automatic };

class SolveRecorder;  // client/render/solve_recorder.h

// A specular vertex of a path's tuple: its object and triangle (the photon side of auto
// mode names tuples this way).
struct TupleVertex {
    std::uint32_t object = 0;
    std::uint32_t triangle = 0;
};

struct IntegratorOptions {
    // bounded: P_T from the cell sampler; enumerate: every listed tuple with P = 1;
    // lighttrace: no caustic estimator on camera paths (the light tracer adds caustics);
    // caustic_irradiance() then enumerates (P = 1); automatic: bounded tuple sampling
    // and the light tracer together, weighted by MIS (mis_weights.h) at receiver points
    // the camera sees directly, bounded alone (weight 1) behind specular vertices;
    // caustic_irradiance() then samples as bounded (no camera, no MIS).
    RenderMode mode = RenderMode::bounded;
    table::GammaChoice gamma;      // bounded and automatic modes
    MisOptions mis;                // automatic mode: camera, photons per sr, heuristic
    int max_specular_depth = 10;   // specular bounces along a camera path
    solve::SolveOptions solve;     // per-tuple exact path solve
    solve::TwoVertexSolveOptions two_vertex_solve;  // per-pair solve (two-bounce tables)
    // bounded mode: keep each cell's table::CellSampler after its first use (about 24
    // bytes per entry + 150 per cell once all are built) instead of rebuilding it per
    // lookup (about 1 us per lookup on plane1k's 26 entries per cell). Same estimates.
    bool cache_cell_samplers = true;
    // When set, the solver calls of the first lookups are recorded there (the
    // recorder's limit; caustics-render --record-solves). Not owned; outlives renders.
    SolveRecorder* solve_recorder = nullptr;
};

// Counters of one or many estimates (summed by the caller).
struct IntegratorStats {
    std::uint64_t lookups = 0;        // cell lookups (one per table of the receiver
                                      // per caustic estimate)
    std::uint64_t tuples_solved = 0;  // selected tuples passed to the solver
    std::uint64_t paths_found = 0;    // admissible paths returned by the solver
    std::uint64_t paths_visible = 0;  // of those, with both segments unoccluded
    std::uint64_t work_exceeded = 0;  // solver calls that hit SolveOptions::max_boxes
    std::uint64_t nonfinite = 0;      // visible paths with E = +inf (exactly on a fold),
                                      // dropped: a zero-measure set of receiver points
};

// What one camera ray brings back.
struct RadianceSample {
    Spectrum total{0.0};    // all light: direct + caustics (also those seen via mirrors)
    Spectrum caustic{0.0};  // the caustic part at a directly visible receiver point
                            // (no specular vertex on the camera side): the AOV that
                            // every mode, the light tracer included, can estimate
};

class Integrator {
public:
    // Checks that every table refers to a light, receiver and chain of `scene` and to
    // specular objects of the right kind; invalid_argument naming the table otherwise.
    // The scene, the Embree scene and the tables must outlive the integrator.
    static Result<Integrator> create(const scene::Scene& scene, const EmbreeScene& embree,
                                     std::span<const table::Table> tables,
                                     const IntegratorOptions& options);

    // Returns the radiance along `ray` (from the camera). Thread-safe (const).
    RadianceSample radiance(const Ray& ray, SampleRng& rng, IntegratorStats* stats) const;

    // Returns the caustic irradiance (W/m^2 per channel; Fresnel, visibility and light
    // intensity included, direct light excluded) at point x of receiver `receiver`
    // arriving on its front side (either side when two-sided), summed over lights and
    // chains. x outside the quad gives 0. Thread-safe (const).
    Spectrum caustic_irradiance(std::size_t receiver, const Vec3& x, SampleRng& rng,
                                IntegratorStats* stats) const;

    // Automatic mode: returns the MIS weight w_L of a photon that landed at hit.point
    // and splats to the camera of options.mis (mis_weights.h); 1 in the other modes,
    // for paths the bounded side cannot sample (no table of the photon's chain, tuple
    // (one triangle, or the ordered pair of a two-event photon) not listed in the cell,
    // P_T = 0) and without a camera. Thread-safe (const).
    double photon_weight(const PhotonHit& hit) const;

    // Automatic mode: returns the bounded side's weight w_B of the path of tuple
    // (object, triangle) of light `light` to x on `receiver` whose geometric term is
    // `irradiance` and branch probability `branch` (1 - F for T, 1 for R), as the
    // camera side applies it (for tests: w_B + photon_weight = 1 on one path).
    double bounded_weight(std::size_t light, std::size_t receiver, std::uint32_t object,
                          std::uint32_t triangle, const Vec3& x, double irradiance,
                          double branch) const;
    // The same for a tuple of any chain: `vertices` one per letter of `chain`, from the
    // light; `branch` the product of the vertices' branch probabilities.
    double bounded_weight(std::size_t light, std::size_t receiver, scene::Chain chain,
                          std::span<const TupleVertex> vertices, const Vec3& x,
                          double irradiance, double branch) const;

    const IntegratorOptions& options() const;

    // Implementation state (per-table cell samplers etc.) lives behind this pointer.
    struct State;
    Integrator(Integrator&&) noexcept;
    Integrator& operator=(Integrator&&) noexcept;
    ~Integrator();

private:
    explicit Integrator(std::unique_ptr<State> state);
    std::unique_ptr<State> m_state;
};

}  // namespace caustics::render
