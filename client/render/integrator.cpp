// SPDX-License-Identifier: Apache-2.0
// Camera paths (ALGORITHM-render §2, conventions in integrator.h): specular vertices until
// the first diffuse hit, there direct light by a shadow ray per point light and, on a
// receiver, the table-driven caustic estimate (caustic_estimator.h).
#include "client/render/integrator.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include <glm/geometric.hpp>

#include "client/render/area_caustics.h"
#include "client/render/area_light.h"
#include "client/render/area_lighting.h"
#include "client/render/caustic_estimator.h"
#include "common/solve/two_vertex_map.h"

namespace caustics::render {

struct Integrator::State {
    const scene::Scene* scene = nullptr;
    const EmbreeScene* embree = nullptr;
    IntegratorOptions options;
    CausticEstimator estimator;
    AreaCausticEstimator area;  // caustics of area lights (area_caustics.h)
};

namespace {

std::string describe(std::size_t k, const table::TableHeader& h) {
    return "table " + std::to_string(k) + " (" + std::string(scene::chain_name(h.chain)) +
           ", light " + std::to_string(h.light) + ", receiver " + std::to_string(h.receiver) +
           ")";
}

Result<void> check_table(const scene::Scene& scene, std::size_t k, const table::Table& t) {
    const table::TableHeader& h = t.header();
    const std::string name = describe(k, h);
    auto bad = [&](const std::string& why) {
        return fail(ErrorCode::invalid_argument, name + ": " + why);
    };
    if (h.light >= scene.lights.size())
        return bad("the scene has " + std::to_string(scene.lights.size()) + " light(s)");
    if (h.receiver >= scene.receivers.size())
        return bad("the scene has " + std::to_string(scene.receivers.size()) +
                   " receiver(s)");
    if (!scene.effects.contains(h.chain))
        return bad("the chain is not among the scene's effects");
    // Every tuple object holds some vertex of the chain: conductors for R, dielectrics
    // for T (a two-bounce table's space holds the objects of both letters).
    const std::string_view letters = scene::chain_name(h.chain);
    const bool wants_conductor = letters.find('R') != std::string_view::npos;
    const bool wants_dielectric = letters.find('T') != std::string_view::npos;
    for (const table::TupleObject& o : h.tuples.objects()) {
        const std::string obj = "tuple object " + std::to_string(o.object);
        if (o.object >= scene.objects.size())
            return bad(obj + " is not an object of the scene");
        const scene::MaterialType type = scene.material_of(o.object).type;
        if (!(type == scene::MaterialType::conductor && wants_conductor) &&
            !(type == scene::MaterialType::dielectric && wants_dielectric))
            return bad(obj + " is not a " +
                       std::string(wants_conductor && wants_dielectric ? "conductor or dielectric"
                                   : wants_conductor                  ? "conductor"
                                                                      : "dielectric"));
        if (scene.mesh_of(o.object).triangle_count() != o.triangle_count)
            return bad(obj + " has " +
                       std::to_string(scene.mesh_of(o.object).triangle_count()) +
                       " triangles, the table " + std::to_string(o.triangle_count));
    }
    return {};
}

}  // namespace

Result<Integrator> Integrator::create(const scene::Scene& scene, const EmbreeScene& embree,
                                      std::span<const table::Table> tables,
                                      const IntegratorOptions& options) {
    if (options.mode == RenderMode::bounded || options.mode == RenderMode::automatic)
        CAUSTICS_TRY(table::validate(options.gamma));
    if (options.mis.camera && options.mis.photons_per_sr.size() != scene.lights.size())
        return fail(ErrorCode::invalid_argument,
                    "auto mode: photons per steradian for " +
                        std::to_string(options.mis.photons_per_sr.size()) +
                        " light(s), the scene has " + std::to_string(scene.lights.size()));
    if (options.max_specular_depth < 0)
        return fail(ErrorCode::invalid_argument, "max_specular_depth must be >= 0");
    for (std::size_t k = 0; k < tables.size(); ++k) {
        CAUSTICS_TRY(check_table(scene, k, tables[k]));
        // Two tables of one (light, receiver, chain) would count its caustic twice.
        for (std::size_t q = 0; q < k; ++q) {
            const auto& a = tables[q].header();
            const auto& b = tables[k].header();
            if (a.light == b.light && a.receiver == b.receiver && a.chain == b.chain)
                return fail(ErrorCode::invalid_argument,
                            describe(k, b) + ": duplicates table " + std::to_string(q));
        }
    }
    auto state = std::unique_ptr<State>(
        new State{&scene, &embree, options, CausticEstimator(scene, embree, tables, options),
                  AreaCausticEstimator(scene, embree, options.solve)});
    return Integrator(std::move(state));
}

Integrator::Integrator(std::unique_ptr<State> state) : m_state(std::move(state)) {}
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;
Integrator::~Integrator() = default;

Spectrum Integrator::caustic_irradiance(std::size_t receiver, const Vec3& x, SampleRng& rng,
                                        IntegratorStats* stats) const {
    const State& s = *m_state;
    if (receiver >= s.scene->receivers.size())
        return Spectrum(0.0);
    const ReceiverSide side =
        s.scene->receivers[receiver].two_sided ? ReceiverSide::both : ReceiverSide::front;
    return s.estimator.irradiance(receiver, x, side, rng, stats) +
           s.area.irradiance(receiver, x, side, rng, stats);
}

namespace {

// Where a specular vertex sends the camera path next, and with what weight.
struct Scatter {
    bool alive = false;
    Vec3 direction{0.0};
    Spectrum weight{0.0};
};

// Camera-side specular scattering of wo = -ray direction at `hit` (integrator.h).
// Conductors are one-sided like the solver's R paths: wo on the shading-normal side and
// the reflected direction on the geometric side the shading normal is on. Dielectrics
// reflect with probability F (weight F / F = 1) or refract (weight (1 - F) / (1 - F) /
// eta^2 = 1 / eta^2, eta = n_far / n_camera-side: radiance scales by (n_i / n_t)^2
// along the light's direction of travel, pbrt-v4 DielectricBxDF, TransportMode::Radiance).
Scatter scatter_specular(const scene::Material& m, const Hit& hit, const Vec3& wo,
                         SampleRng& rng) {
    Scatter out;
    const Vec3& n = hit.shading_normal;
    const Vec3& g = hit.geometric_normal;
    const double cos_o = glm::dot(wo, n);
    if (m.type == scene::MaterialType::conductor) {
        if (!(cos_o > 0.0))
            return out;
        const Vec3 wi = reflect(wo, n);
        if (!(glm::dot(wi, g) * glm::dot(n, g) > 0.0))
            return out;
        return Scatter{true, wi, fresnel_conductor(cos_o, m.eta, m.k)};
    }
    if (cos_o == 0.0)
        return out;
    const bool outside = cos_o > 0.0;
    const Vec3 nn = outside ? n : -n;
    const double eta = outside ? m.ior : 1.0 / m.ior;  // n_far / n_near
    const double f = fresnel_dielectric(std::fabs(cos_o), eta);
    const double side_o = glm::dot(wo, g);
    const auto t = f < 1.0 && rng.uniform() >= f ? refract(wo, nn, eta) : std::nullopt;
    if (t) {
        if (!(glm::dot(*t, g) * side_o < 0.0))
            return out;  // refraction must cross the geometric surface
        return Scatter{true, glm::normalize(*t), Spectrum(1.0 / (eta * eta))};
    }
    const Vec3 wi = reflect(wo, nn);
    if (!(glm::dot(wi, g) * side_o > 0.0))
        return out;
    return Scatter{true, wi, Spectrum(1.0)};
}

}  // namespace

RadianceSample Integrator::radiance(const Ray& ray, SampleRng& rng,
                                    IntegratorStats* stats) const {
    const State& s = *m_state;
    const scene::Scene& sc = *s.scene;
    RadianceSample out;
    Spectrum beta(1.0);
    Vec3 origin = ray.origin, dir = ray.direction;
    double t_min = 0.0;
    for (int depth = 0;; ++depth) {
        const auto hit = s.embree->intersect(origin, dir, t_min, std::numeric_limits<double>::infinity());
        // An emitter in front of the surface (or of nothing) ends the path with its
        // radiance; only before the first diffuse vertex (area_lighting.h: no double
        // counting). Emitters are no Embree geometry and occlude nothing else.
        const double t_hit = hit ? hit->t : std::numeric_limits<double>::infinity();
        if (const auto e = nearest_emitter(sc, origin, dir, t_min, t_hit)) {
            out.total += beta * sc.area_lights[e->light].radiance;
            return out;
        }
        if (!hit)
            return out;
        const scene::Object& obj = sc.objects[hit->object];
        const scene::Material& mat = sc.materials[obj.material];
        const Vec3 wo = -glm::normalize(dir);
        if (mat.is_specular()) {
            if (depth >= s.options.max_specular_depth)
                return out;
            const Scatter sc_out = scatter_specular(mat, *hit, wo, rng);
            if (!sc_out.alive)
                return out;
            beta *= sc_out.weight;
            origin = hit->point;
            dir = sc_out.direction;
            t_min = EmbreeScene::min_offset(origin);
            continue;
        }
        // Diffuse: f = albedo / pi on the front side (both sides, same side, when
        // two-sided); the receiver's normal is its quad's, else the shading normal.
        const Vec3 n = obj.receiver_index >= 0
                           ? sc.receivers[static_cast<std::size_t>(obj.receiver_index)]
                                 .quad.normal()
                           : hit->shading_normal;
        const double cos_o = glm::dot(wo, n);
        if (cos_o == 0.0 || (!obj.two_sided && cos_o < 0.0))
            return out;
        const double side = cos_o > 0.0 ? 1.0 : -1.0;
        const Spectrum f = mat.albedo * std::numbers::inv_pi;
        const Vec3& x = hit->point;
        for (const scene::PointLight& light : sc.lights) {
            // Direct light: f I |cos theta_l| / d^2 V (point light, no MIS: delta).
            const Vec3 d = light.position - x;
            const double d2 = glm::dot(d, d);
            const double cos_l = glm::dot(d, n) / std::sqrt(d2);
            if (!(cos_l * side > 0.0) || s.embree->occluded(x, light.position, k_shadow_epsilon))
                continue;
            out.total += beta * f * light.intensity * (std::fabs(cos_l) / d2);
        }
        if (!sc.area_lights.empty())  // soft shadows: one light sample per area light
            out.total += beta * f * area_direct_irradiance(sc, *s.embree, x, n, side, rng);
        if (obj.receiver_index >= 0 && s.options.mode != RenderMode::lighttrace) {
            const ReceiverSide rs = side > 0.0 ? ReceiverSide::front : ReceiverSide::back;
            // Auto mode, directly seen x: the light tracer samples this path too, so
            // each path gets w_B (mis_weights.h); behind a specular vertex it cannot
            // (its splat goes straight to the eye), so the bounded side keeps weight 1.
            const bool direct_auto = s.options.mode == RenderMode::automatic &&
                                     s.options.mis.camera && depth == 0;
            std::optional<BoundedMis> mis;
            if (direct_auto)
                mis = BoundedMis{s.options.mis.heuristic,
                                 camera_area_density(*s.options.mis.camera, x, n),
                                 &s.options.mis.photons_per_sr};
            const auto r = static_cast<std::size_t>(obj.receiver_index);
            Spectrum e = s.estimator.irradiance(r, x, rs, rng, stats, mis ? &*mis : nullptr);
            // Area lights (no bounds yet): a clean split in auto mode. Where their
            // photons are traced, the directly seen caustic is theirs alone (weight 1,
            // photon_weight); behind a specular vertex only this side reaches it.
            if (!(direct_auto && s.options.mis.area_photons))
                e += s.area.irradiance(r, x, rs, rng, stats);
            const Spectrum c = beta * f * e;
            out.total += c;
            if (depth == 0)
                out.caustic += c;  // no specular vertex on the camera side
        }
        return out;
    }
}

const IntegratorOptions& Integrator::options() const { return m_state->options; }

double Integrator::bounded_weight(std::size_t light, std::size_t receiver,
                                  std::uint32_t object, std::uint32_t triangle,
                                  const Vec3& x, double irradiance, double branch) const {
    const scene::Chain chain =
        m_state->scene->material_of(object).type == scene::MaterialType::conductor
            ? scene::Chain::R
            : scene::Chain::T;
    const CausticEstimator::Vertex v[1] = {{object, triangle}};
    return bounded_weight(light, receiver, chain, v, x, irradiance, branch);
}

double Integrator::bounded_weight(std::size_t light, std::size_t receiver,
                                  scene::Chain chain,
                                  std::span<const TupleVertex> vertices,
                                  const Vec3& x, double irradiance, double branch) const {
    const State& s = *m_state;
    if (s.options.mode != RenderMode::automatic || !s.options.mis.camera)
        return 1.0;
    const auto t = s.estimator.tuple_probability(light, receiver, chain, vertices, x);
    const Vec3 n = s.scene->receivers[receiver].quad.normal();
    return bounded_path_weight(s.options.mis.heuristic,
                               camera_area_density(*s.options.mis.camera, x, n), t.probability,
                               s.options.mis.photons_per_sr[light], branch, irradiance);
}

namespace {

// Returns E_j of a photon's own path, the quantity the camera side gets from its solver
// for the same path (mis_weights.h): the one-bounce path_irradiance, or the two-vertex
// map's irradiance at the photon's (u1, v1) (solve/two_vertex_map.h); 0 when undefined.
double photon_path_irradiance(const scene::Scene& sc, const PhotonHit& hit,
                              const solve::Event* events) {
    const Vec3& light = sc.lights[hit.light].position;
    const scene::SceneReceiver& rec = sc.receivers[hit.receiver];
    const scene::Material& mat1 = sc.material_of(hit.first_object);
    const bounds::SpecularTriangle tri1 =
        bounds::specular_triangle_of(sc.mesh_of(hit.first_object), hit.first_triangle);
    if (hit.events == 1)
        return solve::path_irradiance(tri1, light, hit.first_barycentric.x,
                                      hit.first_barycentric.y, events[0], mat1.ior, hit.point,
                                      rec.quad.normal());
    const solve::ChainVertex first{tri1, events[0], mat1.ior};
    const solve::ChainVertex second{
        bounds::specular_triangle_of(sc.mesh_of(hit.second_object), hit.second_triangle),
        events[1], sc.material_of(hit.second_object).ior};
    const solve::TwoVertexPoint p =
        solve::evaluate_two_vertex(first, second, light, rec.quad, hit.first_barycentric.x,
                                   hit.first_barycentric.y, /*receiver_two_sided=*/true);
    return p.defined ? p.irradiance : 0.0;
}

}  // namespace

double Integrator::photon_weight(const PhotonHit& hit) const {
    const State& s = *m_state;
    if (s.options.mode != RenderMode::automatic || !s.options.mis.camera || hit.events < 1 ||
        hit.events > 2)
        return 1.0;  // only one- and two-event paths have a tuple the bounded side can draw
    if (hit.light >= s.scene->lights.size())
        return 1.0;  // an area light's photon: the directly seen caustic is the photons'
                     // alone (MisOptions::area_photons)
    // The photon's chain (its event kinds from the light) and tuple.
    const CausticEstimator::Vertex vertices[2] = {{hit.first_object, hit.first_triangle},
                                                  {hit.second_object, hit.second_triangle}};
    std::string name;
    solve::Event events[2] = {};
    for (std::size_t k = 0; k < hit.events; ++k) {
        const bool conductor = s.scene->material_of(vertices[k].object).type ==
                               scene::MaterialType::conductor;
        name += conductor ? 'R' : 'T';
        events[k] = conductor ? solve::Event::reflection : solve::Event::refraction;
    }
    const scene::Chain chain = *scene::parse_chain(name);
    const auto t = s.estimator.tuple_probability(
        hit.light, hit.receiver, chain, std::span(vertices, hit.events), hit.point);
    if (!(t.probability > 0.0))
        return 1.0;
    // E_j of the photon's own path (u, v on its first triangle), the quantity the camera
    // side gets from the solver: the same function of the path (mis_weights.h).
    const double e = photon_path_irradiance(*s.scene, hit, events);
    if (!std::isfinite(e) || !(e > 0.0))
        return 1.0;  // exactly on a fold: the camera side drops these paths
    const Vec3 n = s.scene->receivers[hit.receiver].quad.normal();
    return photon_path_weight(s.options.mis.heuristic,
                              camera_area_density(*s.options.mis.camera, hit.point, n),
                              t.probability, s.options.mis.photons_per_sr[hit.light],
                              hit.branch_probability, e);
}

}  // namespace caustics::render
