// SPDX-License-Identifier: Apache-2.0
#include "client/render/bsdf.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <glm/geometric.hpp>

namespace caustics::render {

Vec3 reflect(const Vec3& w, const Vec3& n) { return 2.0 * glm::dot(w, n) * n - w; }

std::optional<Vec3> refract(const Vec3& w, const Vec3& n, double eta) {
    const double cos_i = glm::dot(w, n);
    const double sin2_t = std::max(0.0, 1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return std::nullopt;
    const double cos_t = std::sqrt(1.0 - sin2_t);
    return -w / eta + (cos_i / eta - cos_t) * n;
}

namespace {

// (|r_par|^2 + |r_perp|^2) / 2 for a complex relative IOR (dielectrics: imag = 0).
double fresnel_complex(double cos_i, std::complex<double> eta) {
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    const double sin2_i = 1.0 - cos_i * cos_i;
    const std::complex<double> sin2_t = sin2_i / (eta * eta);
    const std::complex<double> cos_t = std::sqrt(1.0 - sin2_t);
    const std::complex<double> r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    const std::complex<double> r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (std::norm(r_par) + std::norm(r_perp));
}

}  // namespace

double fresnel_dielectric(double cos_i, double eta) {
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) return 1.0;
    return std::min(1.0, fresnel_complex(cos_i, {eta, 0.0}));
}

Spectrum fresnel_conductor(double cos_i, const Vec3& eta, const Vec3& k) {
    Spectrum result;
    for (int c = 0; c < 3; ++c)
        result[c] = std::min(1.0, fresnel_complex(cos_i, {eta[c], k[c]}));
    return result;
}

}  // namespace caustics::render
