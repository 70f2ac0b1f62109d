// SPDX-License-Identifier: Apache-2.0
// Forward-trace validation of solved paths and their generalized geometric term:
// irradiance per unit intensity from the exact (dual-number) Jacobian of the forward
// map (ALGORITHM-render §6).
#include <cmath>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>

#include "common/solve/solve_math.h"
#include "common/solve/specular_solve.h"

namespace caustics::solve {

namespace detail {

std::optional<SpecularPath> validate_path(const bounds::SpecularTriangle& tri,
                                          const Vec3& light, const Vec3& x2, Event event,
                                          double ior, double u, double v,
                                          const SolveOptions& o) {
    const double sl = o.inside_slack;
    if (!(u >= -sl && v >= -sl && u + v <= 1.0 + sl))
        return std::nullopt;
    const Vec3 x1 = tri.p0 + u * tri.e1 + v * tri.e2;
    const Vec3 b = x2 - x1;
    const double b_len = glm::length(b);
    if (!(b_len > 0.0))
        return std::nullopt;
    const Forward<double> f = trace(tri, light, u, v, event, ior, x2, b);
    if (!f.defined)
        return std::nullopt;
    const Vec3 n = tri.n0 + u * tri.dn1 + v * tri.dn2;
    if (event == Event::reflection) {
        const Vec3 g = glm::cross(tri.e1, tri.e2);
        if (!f.entering || !(glm::dot(g, light - x1) * glm::dot(g, n) > 0.0))
            return std::nullopt;
    }
    const Vec3 hit(f.hit.x, f.hit.y, f.hit.z);
    const double tau = glm::dot(b, b) / glm::dot(b, Vec3(f.outgoing.x, f.outgoing.y,
                                                          f.outgoing.z));
    if (!(tau > 0.0) || !(glm::length(hit - x2) <= o.trace_tolerance * b_len))
        return std::nullopt;
    SpecularPath path;
    path.u = u;
    path.v = v;
    path.x1 = x1;
    path.incident = Vec3(f.incident.x, f.incident.y, f.incident.z);
    path.outgoing = b / b_len;
    path.shading_normal = Vec3(f.normal.x, f.normal.y, f.normal.z);
    path.eta = f.eta;
    path.entering = f.entering;
    path.irradiance =
        path_irradiance(tri, light, u, v, event, ior, x2, o.receiver_normal);
    return path;
}

}  // namespace detail

double path_irradiance(const bounds::SpecularTriangle& tri, const Vec3& light, double u,
                       double v, Event event, double ior, const Vec3& x2,
                       const Vec3& receiver_normal) {
    using D = detail::Dual<double>;
    const Vec3 g = glm::cross(tri.e1, tri.e2);
    const double g_len = glm::length(g);
    if (!(g_len > 0.0))
        return 0.0;
    Vec3 plane_normal = receiver_normal;
    if (glm::dot(plane_normal, plane_normal) == 0.0) {
        // Default plane: perpendicular to x2 - x1 (the outgoing ray of a solved path).
        plane_normal = x2 - (tri.p0 + u * tri.e1 + v * tri.e2);
        if (glm::dot(plane_normal, plane_normal) == 0.0)
            return 0.0;
    }
    // Seeds: du/du = 1, dv/dv = 1.
    const D du_seed{u, 1.0, 0.0};
    const D dv_seed{v, 0.0, 1.0};
    const auto f =
        detail::trace(tri, light, du_seed, dv_seed, event, ior, x2, plane_normal);
    if (!f.defined)
        return 0.0;
    // dA2 / (du dv) = |dX/du x dX/dv| (area on the receiver plane).
    const Vec3 hu(f.hit.x.du, f.hit.y.du, f.hit.z.du);
    const Vec3 hv(f.hit.x.dv, f.hit.y.dv, f.hit.z.dv);
    const double area2 = glm::length(glm::cross(hu, hv));
    // Flux through dA1 is I cos(theta1) dA1 / r^2 with the geometric cosine
    // |g^ . w_i| and dA1 / (du dv) = |g|; it lands on dA2.
    const Vec3 w_i(f.incident.x.v, f.incident.y.v, f.incident.z.v);
    const double cos1 = std::fabs(glm::dot(g, w_i)) / g_len;
    const double flux = cos1 / (f.r.v * f.r.v) * g_len;
    if (!(area2 > 0.0))
        return std::numeric_limits<double>::infinity();
    return flux / area2;
}

}  // namespace caustics::solve
