// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle: ray geometry of one bounce and central-difference irradiance.
#include "tests/support/forward_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "common/geometry/triangle.h"

namespace caustics::testing {

Vec3 SpecularTriangle::geometric_normal() const {
    return glm::cross(p[1] - p[0], p[2] - p[0]);
}

bool SpecularTriangle::is_degenerate() const {
    return geometry::Triangle::from_points(p[0], p[1], p[2]).is_degenerate();
}

SpecularTriangle specular_triangle(const geometry::Mesh& mesh, std::size_t tri) {
    SpecularTriangle t;
    for (int k = 0; k < 3; ++k) {
        t.p[static_cast<std::size_t>(k)] = mesh.position(tri, k);
        t.n[static_cast<std::size_t>(k)] = mesh.normal(tri, k);
    }
    return t;
}

std::optional<ForwardHit> extend_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                            const OracleSetup& setup) {
    ForwardHit hit;
    hit.x1 = tri.point(u, v);
    const Vec3 n = tri.shading_normal(u, v);
    const Vec3 d0 = hit.x1 - setup.light;
    const Real n_len = glm::length(n);
    hit.r = glm::length(d0);
    if (!(n_len > 0.0) || !(hit.r > 0.0) || !std::isfinite(n_len) ||
        !std::isfinite(hit.r))
        return std::nullopt;
    const Vec3 nh = n / n_len;
    const Vec3 dh = d0 / hit.r;
    hit.incident = dh;
    hit.shading_normal = nh;
    const Real cos_n = glm::dot(nh, dh);  // < 0: light on the shading-normal side
    hit.entering = glm::dot(n, d0) < 0.0;

    if (setup.event == SpecularEvent::reflection) {
        // d1 = d0^ - 2 (n^ . d0^) n^
        hit.outgoing = dh - 2.0 * cos_n * nh;
        hit.eta = 1.0;
        const Vec3 g = tri.geometric_normal();
        const Real side = glm::dot(g, setup.light - hit.x1) * glm::dot(g, n);
        hit.side_ok = hit.entering && side > 0.0;
    } else {
        // Snell, unit form: t = eta d^ + (eta c - sqrt(k)) m, m = normal on the incident
        // side, c = -m . d^ = cos(theta_i), k = 1 - eta^2 (1 - c^2) = cos^2(theta_t).
        const Vec3 m = hit.entering ? nh : -nh;
        const Real c = hit.entering ? -cos_n : cos_n;
        hit.eta = hit.entering ? 1.0 / setup.ior : setup.ior;
        const Real k = 1.0 - hit.eta * hit.eta * (1.0 - c * c);
        if (!(k >= 0.0))
            return std::nullopt;  // total internal reflection
        hit.outgoing = glm::normalize(hit.eta * dh + (hit.eta * c - std::sqrt(k)) * m);
        hit.side_ok = true;
    }

    // x1 + tau d1 = origin + u2 edge_u + v2 edge_v (plane hit, then in-plane
    // coordinates).
    const geometry::Receiver& rec = setup.receiver;
    const Vec3 plane_n = rec.scaled_normal();
    const Real denom = glm::dot(plane_n, hit.outgoing);
    if (!(std::fabs(denom) > 0.0))
        return std::nullopt;
    hit.tau = glm::dot(plane_n, rec.origin - hit.x1) / denom;
    if (!std::isfinite(hit.tau))
        return std::nullopt;
    hit.x2 = hit.x1 + hit.tau * hit.outgoing;
    const Vec2 uv2 = rec.uv_of(hit.x2);
    hit.u2 = uv2.x;
    hit.v2 = uv2.y;
    hit.on_receiver =
        hit.tau > 0.0 && hit.u2 >= 0.0 && hit.u2 <= 1.0 && hit.v2 >= 0.0 && hit.v2 <= 1.0;
    return hit;
}

std::optional<ForwardHit> trace_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                           const OracleSetup& setup) {
    if (!(u >= 0.0 && v >= 0.0 && u + v <= 1.0) || tri.is_degenerate())
        return std::nullopt;
    std::optional<ForwardHit> hit = extend_one_bounce(tri, u, v, setup);
    if (!hit || !hit->side_ok || !hit->on_receiver)
        return std::nullopt;
    return hit;
}

std::optional<ForwardHit> trace_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                           const Vec3& light,
                                           const geometry::Receiver& receiver,
                                           SpecularEvent event, Real ior) {
    OracleSetup setup;
    setup.light = light;
    setup.receiver = receiver;
    setup.event = event;
    setup.ior = ior;
    return trace_one_bounce(tri, u, v, setup);
}

namespace {

// Central differences of x2 at step h: (dx2/du, dx2/dv); false where a stencil point is
// undefined or switches between entering and exiting (the map is not smooth there).
bool central_derivatives(const SpecularTriangle& tri, Real u, Real v, Real h,
                         const OracleSetup& setup, bool entering, Vec3& du, Vec3& dv,
                         Real& magnitude) {
    const std::optional<ForwardHit> up = extend_one_bounce(tri, u + h, v, setup);
    const std::optional<ForwardHit> um = extend_one_bounce(tri, u - h, v, setup);
    const std::optional<ForwardHit> vp = extend_one_bounce(tri, u, v + h, setup);
    const std::optional<ForwardHit> vm = extend_one_bounce(tri, u, v - h, setup);
    if (!up || !um || !vp || !vm)
        return false;
    for (const ForwardHit* s : {&*up, &*um, &*vp, &*vm}) {
        if (s->entering != entering)
            return false;
        magnitude = std::max(magnitude, glm::length(s->x2) + std::fabs(s->tau));
    }
    du = (up->x2 - um->x2) / (2.0 * h);
    dv = (vp->x2 - vm->x2) / (2.0 * h);
    return true;
}

}  // namespace

IrradianceEstimate irradiance_fd(const SpecularTriangle& tri, Real u, Real v,
                                 const OracleSetup& setup, const FdOptions& options) {
    IrradianceEstimate est;
    const Vec3 g = tri.geometric_normal();
    const Real g_len = glm::length(g);
    if (!(g_len > 0.0)) {
        est.reliable = true;  // no area, no flux
        return est;
    }
    const std::optional<ForwardHit> center = extend_one_bounce(tri, u, v, setup);
    if (!center) {
        est.error = std::numeric_limits<Real>::infinity();
        return est;
    }
    // Flux through dA1 is I cos(theta1) dA1 / r^2; it lands on dA2.
    const Real cos1 = std::fabs(glm::dot(g, center->incident)) / g_len;
    const Real flux_density = cos1 / (center->r * center->r) * g_len;

    const Real h = options.step;
    Vec3 du1, dv1, du2, dv2;
    Real magnitude = glm::length(center->x2) + std::fabs(center->tau);
    const bool ok1 =
        central_derivatives(tri, u, v, h, setup, center->entering, du1, dv1, magnitude);
    const bool ok2 = central_derivatives(tri, u, v, 0.5 * h, setup, center->entering, du2,
                                         dv2, magnitude);
    if (!ok1 || !ok2) {
        est.error = std::numeric_limits<Real>::infinity();
        return est;
    }
    // Richardson: the central-difference error is O(h^2), so (4 D(h/2) - D(h)) / 3.
    const Vec3 du_r = (4.0 * du2 - du1) / 3.0;
    const Vec3 dv_r = (4.0 * dv2 - dv1) / 3.0;
    const Real area1 = glm::length(glm::cross(du1, dv1));
    const Real area2 = glm::length(glm::cross(du2, dv2));
    const Real area_r = glm::length(glm::cross(du_r, dv_r));
    const Real e1 = flux_density / area1;
    const Real e2 = flux_density / area2;
    est.value = flux_density / area_r;
    if (!std::isfinite(e1) || !std::isfinite(e2) || !std::isfinite(est.value) ||
        !(area_r > 0.0)) {
        est.error = std::numeric_limits<Real>::infinity();
        return est;
    }
    // Roundoff of a difference quotient: ~ eps |x2| / h per derivative, relative to |D|.
    const Real eps = std::numeric_limits<Real>::epsilon();
    const Real round_rel = 8.0 * eps * magnitude / (0.5 * h) *
                           (1.0 / glm::length(du_r) + 1.0 / glm::length(dv_r));
    // Spread of E(h), E(h/2) and E_rich relative to the smallest: at a fold the
    // extrapolation itself runs away (det -> 0), so E_rich alone must not be the scale.
    const Real e_min = std::min({e1, e2, est.value});
    const Real e_max = std::max({e1, e2, est.value});
    est.discrepancy = (e_max - e_min) / e_min;
    est.error = std::fabs(est.value - e2) + est.value * round_rel;
    est.reliable =
        est.discrepancy <= options.reliable_rel_tol && std::isfinite(est.error);
    return est;
}

}  // namespace caustics::testing
