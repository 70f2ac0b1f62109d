// SPDX-License-Identifier: Apache-2.0
// Brute-force two-vertex forward trace and central-difference irradiance.
#include "tests/support/two_vertex_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace caustics::testing {
namespace {

struct Scattered {
    Vec3 dir{0.0};
    bool entering = true;
    bool side_ok = false;
};

// Scatters the unit incident direction d at a point of vertex v with unnormalized shading
// normal n: the outgoing direction, the entering side and v's side rule.
std::optional<Scattered> scatter(const OracleVertex& v, const Vec3& n, const Vec3& d) {
    const Real n_len = glm::length(n);
    if (!(n_len > 0.0) || !std::isfinite(n_len))
        return std::nullopt;
    const Vec3 nh = n / n_len;
    Scattered s;
    s.entering = glm::dot(n, d) < 0.0;
    if (v.event == SpecularEvent::reflection) {
        const Vec3 g = v.tri.geometric_normal();
        s.dir = glm::reflect(d, nh);
        s.side_ok = s.entering && glm::dot(g, -d) * glm::dot(g, n) > 0.0;
        return s;
    }
    const Vec3 facing = s.entering ? nh : -nh;  // against d
    const Real eta = s.entering ? 1.0 / v.ior : v.ior;
    const Real cos_i = -glm::dot(facing, d);
    if (1.0 - eta * eta * (1.0 - cos_i * cos_i) < 0.0)
        return std::nullopt;  // total internal reflection
    s.dir = glm::normalize(glm::refract(d, facing, eta));
    s.side_ok = true;
    return s;
}

// Hit of the ray x + tau d with the plane through `origin` with normal `normal`.
bool hit_plane(const Vec3& x, const Vec3& d, const Vec3& origin, const Vec3& normal,
               Real& tau) {
    const Real denom = glm::dot(normal, d);
    if (!(std::fabs(denom) > 0.0))
        return false;
    tau = glm::dot(normal, origin - x) / denom;
    return std::isfinite(tau);
}

}  // namespace

std::optional<TwoVertexHit> extend_two_vertex(const TwoVertexSetup& setup, Real u1, Real v1) {
    const SpecularTriangle& t1 = setup.first.tri;
    const SpecularTriangle& t2 = setup.second.tri;
    TwoVertexHit h;
    h.x1 = t1.point(u1, v1);
    const Vec3 to_x1 = h.x1 - setup.light;
    h.r = glm::length(to_x1);
    if (!(h.r > 0.0))
        return std::nullopt;
    h.d0 = to_x1 / h.r;
    const auto s1 = scatter(setup.first, t1.shading_normal(u1, v1), h.d0);
    if (!s1)
        return std::nullopt;
    h.d1 = s1->dir;
    h.entering1 = s1->entering;
    // T2's plane, then barycentrics of the hit (least squares = exact in the plane).
    if (!hit_plane(h.x1, h.d1, t2.p[0], t2.geometric_normal(), h.tau1))
        return std::nullopt;
    h.x2 = h.x1 + h.tau1 * h.d1;
    const geometry::Receiver t2_frame{t2.p[0], t2.p[1] - t2.p[0], t2.p[2] - t2.p[0]};
    const Vec2 b2 = t2_frame.uv_of(h.x2);
    h.u2 = b2.x;
    h.v2 = b2.y;
    const auto s2 = scatter(setup.second, t2.shading_normal(h.u2, h.v2), h.d1);
    if (!s2)
        return std::nullopt;
    h.d2 = s2->dir;
    h.entering2 = s2->entering;
    const geometry::Receiver& rec = setup.receiver;
    if (!hit_plane(h.x2, h.d2, rec.origin, rec.scaled_normal(), h.tau2))
        return std::nullopt;
    h.x3 = h.x2 + h.tau2 * h.d2;
    const Vec2 b3 = rec.uv_of(h.x3);
    h.u3 = b3.x;
    h.v3 = b3.y;
    const bool front = glm::dot(h.d2, rec.scaled_normal()) < 0.0;
    h.sides_ok = s1->side_ok && s2->side_ok && h.tau1 > 0.0 && h.tau2 > 0.0 &&
                 (front || setup.receiver_two_sided);
    h.inside = u1 >= 0.0 && v1 >= 0.0 && u1 + v1 <= 1.0 && h.u2 >= 0.0 && h.v2 >= 0.0 &&
               h.u2 + h.v2 <= 1.0;
    h.admissible = h.sides_ok && h.inside;
    h.on_receiver = h.u3 >= 0.0 && h.u3 <= 1.0 && h.v3 >= 0.0 && h.v3 <= 1.0;
    return h;
}

std::optional<TwoVertexHit> trace_two_vertex(const TwoVertexSetup& setup, Real u1, Real v1) {
    if (setup.first.tri.is_degenerate() || setup.second.tri.is_degenerate())
        return std::nullopt;
    auto h = extend_two_vertex(setup, u1, v1);
    if (!h || !h->admissible)
        return std::nullopt;
    return h;
}

namespace {

// Central differences of (u3, v3) at step h: d(u3)/du1 etc. False where a stencil point is
// undefined or changes a vertex's entering side.
bool receiver_derivatives(const TwoVertexSetup& s, Real u, Real v, Real h,
                          const TwoVertexHit& c, Real& det, Real& scale) {
    const auto up = extend_two_vertex(s, u + h, v), um = extend_two_vertex(s, u - h, v);
    const auto vp = extend_two_vertex(s, u, v + h), vm = extend_two_vertex(s, u, v - h);
    if (!up || !um || !vp || !vm)
        return false;
    for (const TwoVertexHit* p : {&*up, &*um, &*vp, &*vm}) {
        if (p->entering1 != c.entering1 || p->entering2 != c.entering2)
            return false;
        scale = std::max({scale, std::fabs(p->u3), std::fabs(p->v3)});
    }
    const Real a = (up->u3 - um->u3) / (2.0 * h), b = (vp->u3 - vm->u3) / (2.0 * h);
    const Real cc = (up->v3 - um->v3) / (2.0 * h), d = (vp->v3 - vm->v3) / (2.0 * h);
    det = a * d - b * cc;
    return std::isfinite(det);
}

}  // namespace

IrradianceEstimate two_vertex_irradiance_fd(const TwoVertexSetup& setup, Real u1, Real v1,
                                            const FdOptions& options) {
    IrradianceEstimate est;
    const Vec3 g = setup.first.tri.geometric_normal();
    const Real g_len = glm::length(g);
    if (!(g_len > 0.0)) {
        est.reliable = true;
        return est;
    }
    est.error = std::numeric_limits<Real>::infinity();
    const auto c = extend_two_vertex(setup, u1, v1);
    if (!c)
        return est;
    // Flux I cos(theta1) dA1 / r^2 through dA1 lands on dA3.
    const Real cos1 = std::fabs(glm::dot(g, c->d0)) / g_len;
    const Real flux = cos1 / (c->r * c->r) * g_len / setup.receiver.area();
    const Real h = options.step;
    Real det1 = 0, det2 = 0, scale = std::max(std::fabs(c->u3), std::fabs(c->v3));
    if (!receiver_derivatives(setup, u1, v1, h, *c, det1, scale) ||
        !receiver_derivatives(setup, u1, v1, 0.5 * h, *c, det2, scale))
        return est;
    // det is a product of O(h^2)-accurate differences: Richardson on det itself.
    const Real det_r = (4.0 * det2 - det1) / 3.0;
    const Real e1 = flux / std::fabs(det1), e2 = flux / std::fabs(det2);
    est.value = flux / std::fabs(det_r);
    if (!std::isfinite(e1) || !std::isfinite(e2) || !std::isfinite(est.value) ||
        !(std::fabs(det_r) > 0.0))
        return est;
    const Real eps = std::numeric_limits<Real>::epsilon();
    // Roundoff of the quotients ~ eps scale / h each, relative to sqrt|det| per factor.
    const Real round_rel = 8.0 * eps * scale / (0.5 * h) / std::sqrt(std::fabs(det_r));
    const Real e_min = std::min({e1, e2, est.value});
    const Real e_max = std::max({e1, e2, est.value});
    est.discrepancy = (e_max - e_min) / e_min;
    est.error = std::fabs(est.value - e2) + est.value * round_rel;
    est.reliable = est.discrepancy <= options.reliable_rel_tol && std::isfinite(est.error);
    return est;
}

}  // namespace caustics::testing
