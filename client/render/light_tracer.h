// SPDX-License-Identifier: Apache-2.0
// LightTracer: the plain unbiased baseline (`--mode lighttrace`): photons from each point
// light through the specular surfaces to the first diffuse hit, kept when their specular
// events form a chain the tables cover (the conventions of integrator.h), then splatted
// to the camera or deposited in receiver cells.
//
// Emission: for light l, uniformly over the cone of directions around the bounding
// sphere (centre c, radius r) of the specular objects that can hold the first event of a
// covered chain: cos(theta) = 1 - xi (1 - cos_max), cos_max = sqrt(1 - r^2 / |c - L|^2),
// pdf = 1 / Omega, Omega = 2 pi (1 - cos_max); the whole sphere (Omega = 4 pi) when the
// light is inside it. Every specular-first path starts inside the cone, so nothing it
// misses can carry caustic light. Of N photons, each starts with flux
//   Phi_0 = I Omega / N    (W per channel: I dw / (N pdf)),
// so that E[sum_k Phi_k 1(x_k in A)] = int_A E dA for every receiver area A: the photons
// estimate the caustic irradiance E (ALGORITHM-render §6.3: E = F I dw_L / dA_x).
//
// Area lights (scene.h AreaLight) have light indices after the point lights: light
// lights.size() + a is Scene::area_lights[a]. Their photons start at a point y uniform by
// area (pdf 1 / A, area_light.h) in a direction uniform over the cone from y around the
// same bounding sphere (pdf 1 / Omega(y); the whole sphere when y is inside it), with
//   Phi_0 = L cos_l A Omega(y) / N,  cos_l = n_y . w (a photon with cos_l <= 0 is dropped),
// the estimate L cos_l dA dw / (N pdf) of the flux emitted, restricted to the directions
// that can reach a first specular event. Point-light photons are unchanged.
//
// Events (the same admissibility as solve::solve_paths, so every mode counts the same
// paths): a conductor hit needs the light on the shading-normal side, d . n < 0, and
// (g . -d)(g . n) > 0 (g the geometric normal); the photon reflects about the
// interpolated shading normal and its flux is multiplied by fresnel_conductor per
// channel. A dielectric hit reflects with probability F = fresnel_dielectric and refracts
// otherwise, the flux unchanged either way (the choice probability cancels F and 1 - F;
// flux, not radiance, so no eta^2; total internal reflection has F = 1, so no T event).
// A photon is dropped as soon as its events (kind and object) are no prefix of a
// covered chain, or when it lands on a diffuse surface that is not a receiver of a
// covered chain, or on a receiver's back (unless two-sided). Two-bounce chains (RR, RT,
// TR, TT; CONTRACT.md "Admissible vertex") apply the same rule at each vertex, with the
// incident direction of the segment that arrives there; the segment between the
// vertices is the traced ray, so whatever it hits first is the next event (the other
// modes' inner visibility segment), and a third specular hit ends the photon.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "client/render/bsdf.h"
#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/sample_rng.h"
#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::render {

// One (light, receiver, chain) whose caustic light the tables carry, and the objects
// whose triangles the chain's specular vertices may lie on (sorted object ids).
struct CoveredChain {
    scene::Chain chain = scene::Chain::R;
    std::size_t light = 0;
    std::size_t receiver = 0;
    std::vector<std::uint32_t> objects;

    friend bool operator==(const CoveredChain&, const CoveredChain&) = default;
};

// Returns the chains the tables cover (from their headers and tuple spaces), in table
// order.
std::vector<CoveredChain> covered_chains(std::span<const table::Table> tables);

// Returns the chains of bounds::plan_tables(scene) without computing any table: its
// one-bounce tables (what compute_tables computes; a unit test keeps the two equal), its
// two-bounce tables (planned, not computed yet), then every chain of
// bounds::table_chains for every area light and receiver (two-bounce ones included).
// Lighttrace mode uses it (it needs no tables): it is the one mode that renders
// two-bounce caustics today.
std::vector<CoveredChain> covered_chains(const scene::Scene& scene);

// Returns the area lights' chains of the camera-side area estimator (area_chains(scene):
// one-bounce), light index after the point lights: auto mode's photons add them to the
// tables' chains.
std::vector<CoveredChain> area_covered_chains(const scene::Scene& scene);

// The emission cone of one light.
struct EmissionCone {
    Vec3 axis{0.0, 0.0, 1.0};  // unit, light -> sphere centre
    double cos_max = -1.0;     // -1: the whole sphere
    double solid_angle = 0.0;  // Omega; 0: this light has no covered chain (no photons)
};

// A sphere around the specular objects a light's covered chains can start at.
struct BoundingSphere {
    Vec3 centre{0.0};
    double radius = 0.0;
    bool used = false;  // false: the light has no covered chain (no photons)
};

// Returns the cone of directions from `from` around `sphere` (the whole sphere of
// directions when `from` is inside it, widened by a relative 1e-9).
EmissionCone cone_towards(const Vec3& from, const BoundingSphere& sphere);

// A photon that arrived at a receiver after a covered chain.
struct PhotonHit {
    std::size_t light = 0;
    std::size_t receiver = 0;  // Scene::receivers index
    Vec3 point{0.0};           // on the receiver quad
    Vec3 direction{0.0};       // unit direction of travel at arrival
    Spectrum flux{0.0};        // Phi_0 times the Fresnel factors (W per channel)
    // The specular events on the way and the first one's triangle, barycentrics (as
    // Hit) and branch probability (1 for a conductor, 1 - F for a refraction): what
    // auto mode's MIS weight needs (Integrator::photon_weight).
    std::size_t events = 0;
    std::uint32_t first_object = 0;
    std::uint32_t first_triangle = 0;
    Vec2 first_barycentric{0.0};
    double first_branch_probability = 1.0;
};

// One light-tracing splat: the photon's contribution to pixel (x, y).
struct Splat {
    int x = 0;
    int y = 0;
    Spectrum value{0.0};
};

// Counters (summed by the caller).
struct LightTraceStats {
    std::uint64_t emitted = 0;   // photons traced
    std::uint64_t landed = 0;    // photons returned by trace_photon
    std::uint64_t splatted = 0;  // of those, splats that reached the image
};

class LightTracer {
public:
    // Prepares the emission cones. Fails (invalid_argument) when a covered chain names a
    // light, receiver or object the scene does not have. References must outlive it.
    static Result<LightTracer> create(const scene::Scene& scene, const EmbreeScene& embree,
                                      std::vector<CoveredChain> covered);

    // Returns the cone photons of point light `light` are emitted in (solid_angle 0:
    // none). Requires light < the scene's point-light count.
    const EmissionCone& cone(std::size_t light) const { return m_cones[light]; }
    // Returns the number of lights: point lights, then area lights.
    std::size_t light_count() const { return m_spheres.size(); }
    // Returns the number of point lights (the first lights; those with a cone()).
    std::size_t point_light_count() const { return m_cones.size(); }
    // True when light `light` emits photons (it has a covered chain).
    bool emits(std::size_t light) const {
        return m_spheres[light].used &&
               (light >= m_cones.size() || m_cones[light].solid_angle > 0.0);
    }

    // Traces one photon of `light`, one of `photon_count` emitted in this pass (its
    // starting flux is I Omega / photon_count). Returns where it lands on a receiver
    // after a covered chain, or nullopt. Thread-safe (const).
    std::optional<PhotonHit> trace_photon(std::size_t light, std::uint64_t photon_count,
                                          SampleRng& rng, LightTraceStats* stats) const;

    // Returns the pixel and value of the eye connection of `hit`, or nullopt when the
    // eye is behind the receiver side the photon arrived on, the point projects outside
    // the image or the segment to the eye is occluded. Thread-safe (const).
    std::optional<Splat> splat(const PhotonHit& hit, const Camera& camera) const;

    // Returns the receiver albedo / pi: the diffuse BSDF of receiver `receiver`.
    Spectrum receiver_brdf(std::size_t receiver) const;

private:
    LightTracer() = default;
    bool prefix_covered(std::size_t light, const std::uint8_t* kinds,
                        const std::uint32_t* objects, std::size_t length) const;
    bool chain_covered(std::size_t light, std::size_t receiver, const std::uint8_t* kinds,
                       const std::uint32_t* objects, std::size_t length) const;

    const scene::Scene* m_scene = nullptr;
    const EmbreeScene* m_embree = nullptr;
    std::vector<CoveredChain> m_covered;
    std::vector<EmissionCone> m_cones;      // per point light
    std::vector<BoundingSphere> m_spheres;  // per light (point lights, then area lights)
    std::size_t m_max_events = 0;       // longest covered chain
};

}  // namespace caustics::render
