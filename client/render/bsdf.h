// SPDX-License-Identifier: Apache-2.0
// Specular scattering shared by every render mode: mirror reflection, Snell refraction
// and exact unpolarized Fresnel (conductor with complex IOR, dielectric). Directions
// follow pbrt's convention: both point away from the surface.
#pragma once

#include <optional>

#include "common/geometry/vec.h"

namespace caustics::render {

// RGB weights (per channel factors: Fresnel, albedo, throughput).
using Spectrum = Vec3;

// Returns the mirror direction of `w` about unit `n`: 2 (w . n) n - w.
Vec3 reflect(const Vec3& w, const Vec3& n);

// Returns the refracted direction for unit `w` on the side of unit `n` (w . n > 0), with
// eta = n_transmitted / n_incident, or nullopt on total internal reflection. Snell:
// sin(theta_t) = sin(theta_i) / eta, result = -w / eta + (cos_i / eta - cos_t) n.
std::optional<Vec3> refract(const Vec3& w, const Vec3& n, double eta);

// Unpolarized reflectance of a dielectric interface for cos_i = |cos theta_i| in [0, 1]
// and eta = n_t / n_i: (|r_par|^2 + |r_perp|^2) / 2 with
//   r_par = (eta cos_i - cos_t) / (eta cos_i + cos_t),
//   r_perp = (cos_i - eta cos_t) / (cos_i + eta cos_t);  1 on total internal reflection.
double fresnel_dielectric(double cos_i, double eta);

// Unpolarized reflectance of a conductor with complex relative IOR eta + i k, per channel,
// for cos_i = |cos theta_i| in [0, 1]: the formula above with complex eta and
// cos_t = sqrt(1 - sin_i^2 / eta^2) (principal branch). At normal incidence this is
// ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2); Au (eta 0.143, 0.375, 1.442; k 3.982, 2.385,
// 1.603) gives about (0.967, 0.801, 0.325) (ALGORITHM-render §1).
Spectrum fresnel_conductor(double cos_i, const Vec3& eta, const Vec3& k);

}  // namespace caustics::render
