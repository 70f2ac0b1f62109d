// SPDX-License-Identifier: Apache-2.0
#include "client/render/light_tracer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

#include "client/render/area_caustics.h"
#include "client/render/area_light.h"
#include "common/bounds/table_plan.h"
#include "common/geometry/mesh.h"

namespace caustics::render {
namespace {

constexpr std::size_t k_max_events = 2;  // the longest chain name (RR, RT, TR, TT)
// Relative epsilon of the eye connection's shadow ray (as the integrator's shadow rays).
constexpr double k_eye_epsilon = 1e-6;

std::uint8_t event_kind_of(scene::MaterialType type) {
    return type == scene::MaterialType::conductor ? std::uint8_t{'R'} : std::uint8_t{'T'};
}

// Sets s, t so that (s, t, n) is orthonormal, for unit n (Duff et al. 2017, JCGT 6(1)).
void orthonormal_basis(const Vec3& n, Vec3* s, Vec3* t) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    *s = Vec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    *t = Vec3(b, sign + n.y * n.y * a, -n.y);
}

// Uniform direction in the cone: cos(theta) = 1 - xi1 (1 - cos_max), phi = 2 pi xi2.
Vec3 sample_cone(const EmissionCone& cone, SampleRng& rng) {
    const double xi1 = rng.uniform(), xi2 = rng.uniform();
    const double cos_t = 1.0 - xi1 * (1.0 - cone.cos_max);
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * std::numbers::pi * xi2;
    Vec3 s, t;
    orthonormal_basis(cone.axis, &s, &t);
    return glm::normalize(cos_t * cone.axis + sin_t * (std::cos(phi) * s +
                                                        std::sin(phi) * t));
}

}  // namespace

EmissionCone cone_towards(const Vec3& from, const BoundingSphere& sphere) {
    EmissionCone cone;
    const Vec3 to_centre = sphere.centre - from;
    const double dist = glm::length(to_centre);
    const double radius = sphere.radius;
    if (dist <= radius * (1.0 + 1e-9)) {
        cone.cos_max = -1.0;  // inside the sphere: emit everywhere
        cone.solid_angle = 4.0 * std::numbers::pi;
        return cone;
    }
    const double sin2 = (radius / dist) * (radius / dist);
    cone.axis = to_centre / dist;
    cone.cos_max = std::sqrt(1.0 - sin2);
    // 1 - cos_max = sin^2 / (1 + cos_max), without cancellation for small cones.
    cone.solid_angle = 2.0 * std::numbers::pi * sin2 / (1.0 + cone.cos_max);
    return cone;
}

std::vector<CoveredChain> covered_chains(std::span<const table::Table> tables) {
    std::vector<CoveredChain> out;
    for (const table::Table& t : tables) {
        CoveredChain c;
        c.chain = t.chain();
        c.light = t.header().light;
        c.receiver = t.header().receiver;
        for (const table::TupleObject& o : t.header().tuples.objects())
            c.objects.push_back(o.object);
        out.push_back(std::move(c));
    }
    return out;
}

std::vector<CoveredChain> covered_chains(const scene::Scene& scene) {
    std::vector<CoveredChain> out;
    const bounds::ScenePlan plan = bounds::plan_tables(scene);
    for (const auto* plans : {&plan.tables, &plan.two_bounce})
        for (const bounds::TablePlan& p : *plans) {
            CoveredChain c{p.chain, p.light_index, p.receiver.index, {}};
            for (const bounds::PlanObject& o : p.objects)
                c.objects.push_back(o.object_id);
            out.push_back(std::move(c));
        }
    // Area lights: every planned chain, two-bounce ones included (no tables either way).
    for (const scene::Chain chain : bounds::table_chains(scene, nullptr)) {
        std::vector<std::uint32_t> objects;
        for (const int o : bounds::specular_objects_for(scene, chain))
            objects.push_back(static_cast<std::uint32_t>(o));
        for (std::size_t l = 0; l < scene.area_lights.size(); ++l)
            for (std::size_t r = 0; r < scene.receivers.size(); ++r)
                out.push_back(CoveredChain{chain, scene.lights.size() + l, r, objects});
    }
    return out;
}

std::vector<CoveredChain> area_covered_chains(const scene::Scene& scene) {
    // Area lights have no tables; their chains are the area caustic estimator's
    // (one-bounce), light index after the point lights.
    std::vector<CoveredChain> out;
    for (const AreaChain& a : area_chains(scene))
        out.push_back(CoveredChain{a.chain, scene.lights.size() + a.light, a.receiver,
                                   a.objects});
    return out;
}

Result<LightTracer> LightTracer::create(const scene::Scene& scene, const EmbreeScene& embree,
                                        std::vector<CoveredChain> covered) {
    LightTracer lt;
    lt.m_scene = &scene;
    lt.m_embree = &embree;
    // Lights: the point lights, then the area lights (light_tracer.h).
    const std::size_t total_lights = scene.lights.size() + scene.area_lights.size();
    std::vector<geometry::Aabb> boxes(total_lights);
    for (CoveredChain& c : covered) {
        const std::string_view name = scene::chain_name(c.chain);
        if (c.light >= total_lights || c.receiver >= scene.receivers.size())
            return fail(ErrorCode::invalid_argument,
                        "light tracer: chain " + std::string(name) + " names light " +
                            std::to_string(c.light) + " / receiver " +
                            std::to_string(c.receiver) + " the scene does not have");
        std::sort(c.objects.begin(), c.objects.end());
        lt.m_max_events = std::max(lt.m_max_events, name.size());
        for (std::uint32_t o : c.objects) {
            if (o >= scene.objects.size())
                return fail(ErrorCode::invalid_argument,
                            "light tracer: chain " + std::string(name) + " names object " +
                                std::to_string(o) + " the scene does not have");
            // Only objects that can hold the first event widen the emission cone.
            const scene::Material& m = scene.material_of(o);
            if (!m.is_specular() || event_kind_of(m.type) != name[0])
                continue;
            const geometry::Aabb b = geometry::bounds(scene.mesh_of(o));
            geometry::Aabb& acc = boxes[c.light];
            if (b.empty)
                continue;
            acc.lower = acc.empty ? b.lower : glm::min(acc.lower, b.lower);
            acc.upper = acc.empty ? b.upper : glm::max(acc.upper, b.upper);
            acc.empty = false;
        }
    }
    if (lt.m_max_events > k_max_events)
        return fail(ErrorCode::internal, "light tracer: chain longer than two events");
    lt.m_covered = std::move(covered);
    lt.m_cones.resize(scene.lights.size());
    lt.m_spheres.resize(total_lights);
    for (std::size_t l = 0; l < total_lights; ++l) {
        const geometry::Aabb& b = boxes[l];
        if (b.empty)
            continue;
        // Bounding sphere of the box, widened by a relative 1e-9 (and 1e-12 absolute) so
        // rounding cannot shave a grazing direction off the cone.
        BoundingSphere& sphere = lt.m_spheres[l];
        sphere.centre = 0.5 * (b.lower + b.upper);
        sphere.radius = 0.5 * glm::length(b.upper - b.lower) * (1.0 + 1e-9) + 1e-12;
        sphere.used = true;
        if (l < scene.lights.size())
            lt.m_cones[l] = cone_towards(scene.lights[l].position, sphere);
    }
    return lt;
}

bool LightTracer::prefix_covered(std::size_t light, const std::uint8_t* kinds,
                                 const std::uint32_t* objects, std::size_t length) const {
    for (const CoveredChain& c : m_covered) {
        const std::string_view name = scene::chain_name(c.chain);
        if (c.light != light || name.size() < length)
            continue;
        bool ok = true;
        for (std::size_t k = 0; k < length && ok; ++k)
            ok = name[k] == kinds[k] &&
                 std::binary_search(c.objects.begin(), c.objects.end(), objects[k]);
        if (ok)
            return true;
    }
    return false;
}

bool LightTracer::chain_covered(std::size_t light, std::size_t receiver,
                                const std::uint8_t* kinds, const std::uint32_t* objects,
                                std::size_t length) const {
    for (const CoveredChain& c : m_covered) {
        const std::string_view name = scene::chain_name(c.chain);
        if (c.light != light || c.receiver != receiver || name.size() != length)
            continue;
        bool ok = true;
        for (std::size_t k = 0; k < length && ok; ++k)
            ok = name[k] == kinds[k] &&
                 std::binary_search(c.objects.begin(), c.objects.end(), objects[k]);
        if (ok)
            return true;
    }
    return false;
}

std::optional<PhotonHit> LightTracer::trace_photon(std::size_t light,
                                                   std::uint64_t photon_count,
                                                   SampleRng& rng,
                                                   LightTraceStats* stats) const {
    if (!emits(light) || photon_count == 0)
        return std::nullopt;
    if (stats)
        ++stats->emitted;
    Vec3 origin(0.0), dir(0.0);
    Spectrum flux(0.0);
    if (light < m_cones.size()) {
        const EmissionCone& cone = m_cones[light];
        origin = m_scene->lights[light].position;
        dir = sample_cone(cone, rng);
        // Phi_0 = I Omega / N (see the header).
        flux = m_scene->lights[light].intensity *
               (cone.solid_angle / static_cast<double>(photon_count));
    } else {
        // Area light: y uniform by area, then a direction uniform in the cone from y
        // around the sphere; Phi_0 = L cos_l A Omega(y) / N (see the header).
        const scene::AreaLight& al = m_scene->area_lights[light - m_cones.size()];
        const double xi1 = rng.uniform(), xi2 = rng.uniform();
        const AreaLightSample y = sample_area_light(al, xi1, xi2);
        const EmissionCone cone = cone_towards(y.point, m_spheres[light]);
        origin = y.point;
        dir = sample_cone(cone, rng);
        const double cos_l = emission_cosine(y, dir);
        if (!(cos_l > 0.0))
            return std::nullopt;
        flux = al.radiance *
               (cos_l * y.area * cone.solid_angle / static_cast<double>(photon_count));
    }

    std::uint8_t kinds[k_max_events];
    std::uint32_t objects[k_max_events];
    std::size_t events = 0;
    std::uint32_t first_triangle = 0;
    Vec2 first_barycentric{0.0};
    double first_branch = 1.0;
    double t_min = 0.0;
    for (;;) {
        const std::optional<Hit> hit =
            m_embree->intersect(origin, dir, t_min, std::numeric_limits<double>::infinity());
        if (!hit)
            return std::nullopt;
        const scene::Object& object = m_scene->objects[hit->object];
        const scene::Material& material = m_scene->materials[object.material];
        if (!material.is_specular()) {
            if (events == 0 || !object.receiver || object.receiver_index < 0)
                return std::nullopt;
            const auto receiver = static_cast<std::size_t>(object.receiver_index);
            if (!chain_covered(light, receiver, kinds, objects, events))
                return std::nullopt;
            const scene::SceneReceiver& rec = m_scene->receivers[receiver];
            // Front side: travelling against the normal (CONTRACT.md receivers).
            if (!(glm::dot(dir, rec.quad.normal()) < 0.0) && !rec.two_sided)
                return std::nullopt;
            if (stats)
                ++stats->landed;
            PhotonHit landed{light, receiver, hit->point, dir, flux};
            landed.events = events;
            landed.first_object = objects[0];
            landed.first_triangle = first_triangle;
            landed.first_barycentric = first_barycentric;
            landed.first_branch_probability = first_branch;
            return landed;
        }
        if (events == m_max_events)
            return std::nullopt;
        const Vec3& n = hit->shading_normal;
        const Vec3 wi = -dir;  // towards where the photon came from
        const double cos_n = glm::dot(wi, n);
        std::uint8_t kind = 'R';
        if (material.type == scene::MaterialType::conductor) {
            // solve_paths' R rule: the light on the shading-normal side, and on the
            // geometric side the shading normal points to.
            const Vec3& g = hit->geometric_normal;
            if (!(cos_n > 0.0) || !(glm::dot(g, wi) * glm::dot(g, n) > 0.0))
                return std::nullopt;
            flux *= fresnel_conductor(std::min(1.0, cos_n), material.eta, material.k);
            dir = glm::normalize(reflect(wi, n));
        } else {
            // Entering when the light is on the shading-normal side (eta = n_t / n_i).
            const bool entering = cos_n > 0.0;
            const Vec3 nn = entering ? n : -n;
            const double eta = entering ? material.ior : 1.0 / material.ior;
            const double cos_i = std::min(1.0, std::abs(cos_n));
            const double reflectance = fresnel_dielectric(cos_i, eta);
            if (rng.uniform() < reflectance) {
                dir = glm::normalize(reflect(wi, nn));
            } else {
                if (events == 0)
                    first_branch = 1.0 - reflectance;
                const std::optional<Vec3> refracted = refract(wi, nn, eta);
                if (!refracted)
                    return std::nullopt;  // unreachable: F = 1 on total internal reflection
                dir = glm::normalize(*refracted);
                kind = 'T';
            }
        }
        // An event on an object of the other kind (a dielectric reflection) matches no
        // chain: R runs over conductors, T over dielectrics (bounds::specular_objects_for).
        if (kind != event_kind_of(material.type))
            return std::nullopt;
        if (events == 0) {
            first_triangle = static_cast<std::uint32_t>(hit->triangle);
            first_barycentric = hit->barycentric;
        }
        kinds[events] = kind;
        objects[events] = static_cast<std::uint32_t>(hit->object);
        ++events;
        if (!prefix_covered(light, kinds, objects, events))
            return std::nullopt;
        origin = hit->point;
        t_min = EmbreeScene::min_offset(origin);
    }
}

Spectrum LightTracer::receiver_brdf(std::size_t receiver) const {
    const scene::SceneReceiver& rec = m_scene->receivers[receiver];
    return m_scene->materials[rec.material].albedo * std::numbers::inv_pi;
}

std::optional<Splat> LightTracer::splat(const PhotonHit& hit, const Camera& camera) const {
    const scene::SceneReceiver& rec = m_scene->receivers[hit.receiver];
    const Vec3 normal = rec.quad.normal();
    const Vec3 to_eye = camera.eye() - hit.point;
    const double dist2 = glm::dot(to_eye, to_eye);
    if (!(dist2 > 0.0))
        return std::nullopt;
    const Vec3 w = to_eye / std::sqrt(dist2);
    const double cos_x = glm::dot(w, normal);
    // f = albedo / pi only between directions on the same side (one-sided rule; the
    // photon's side was checked when it landed).
    if (!(cos_x * glm::dot(-hit.direction, normal) > 0.0))
        return std::nullopt;
    const std::optional<Vec2> p = camera.project(hit.point);
    if (!p)
        return std::nullopt;
    if (m_embree->occluded(hit.point, camera.eye(), k_eye_epsilon))
        return std::nullopt;
    const double cos_c = glm::dot(-w, camera.forward());
    // Pixel j measures I_j = (1 / A_pix) int_pixel L(p) dp over the image plane at
    // distance 1 (Camera::generate_ray samples p uniformly); with dw = cos_c^3 dp and
    // dw = |cos_x| dA / d^2 this is I_j = int_A W_e(x) L(x -> eye) |cos_x| / d^2 V dA,
    // W_e = 1 / (A_pix cos_c^3). L = f E for the diffuse receiver, and the photons
    // estimate E dA by sum_k Phi_k delta(x - x_k), so photon k adds
    //   Phi_k f |cos_x| / (d^2 A_pix cos_c^3)
    // to its pixel (camera.h: W_e; N is already inside Phi_k = I Omega / N).
    const double weight = std::abs(cos_x) /
                          (dist2 * camera.pixel_area() * cos_c * cos_c * cos_c);
    const Spectrum value = hit.flux * receiver_brdf(hit.receiver) * weight;
    const int px = std::min(camera.width() - 1, static_cast<int>(p->x));
    const int py = std::min(camera.height() - 1, static_cast<int>(p->y));
    return Splat{px, py, value};
}

}  // namespace caustics::render
