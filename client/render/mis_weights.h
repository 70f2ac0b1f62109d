// SPDX-License-Identifier: Apache-2.0
// Multiple importance sampling of `--mode auto` (issue 11; docs/AUTO_MODE.md): the
// bounded tuple sampler (camera side) and the light tracer (photon side) both sample
// the path  light L -> x1 (specular, on triangle T) -> x (receiver) -> eye,  and per
// pass each has a density for the receiver point x in the same measure (area on the
// receiver plane), for that one path:
//
//   bounded: the pixel's camera sample lands at x with
//              p_cam(x) = W_e(x) |cos_x| / d^2 = |cos_x| / (d^2 A_pix cos_c^3)
//            (uniform on the pixel's image-plane square of area A_pix at distance 1:
//            dw = cos_c^3 dp and dw = |cos_x| dA / d^2; the same factor the light
//            tracer's splat weight carries, light_tracer.cpp), and the path's tuple is
//            then drawn with P_T, so  p_B = p_cam(x) P_T.
//   photon:  N photons per pass, each emitted uniformly in the cone of solid angle
//            Omega (pdf 1/Omega per unit solid angle at L) and, for a T chain, taking the
//            refraction branch with probability 1 - F. The map from emission direction
//            to landing point has Jacobian dw_L / dA_x = E_j, the path's generalized
//            geometric term (solve::SpecularPath::irradiance: irradiance at x per unit
//            intensity, the quantity the bounds B_T bound). So
//              p_L = N q E_j / Omega,  q = 1 (R) or 1 - F (T).
//
// With weights w_B + w_L = 1 on every path that both can sample (and w = 1 for a
// technique alone: caustics seen through a specular vertex on the camera side, or a
// tuple missing from the cell's list), the sum of the two weighted estimates is
// unbiased for the pixel (Veach 1997, §9.2). Heuristics (Veach's, beta = 2 for power):
//   balance: w_B = p_B / (p_B + p_L);  power: w_B = p_B^2 / (p_B^2 + p_L^2).
// The bounded estimate of the path is then  f F I E_j / P_T * w_B  and the photon's
// splat  Phi f p_cam(x) * w_L  with Phi = I Omega F_R / N.
//
// The balance of the two (B_T >= E_j on the cell, conservative bound): for P_T < 1,
//   p_L / p_B = N q E_j / (Omega p_cam gamma B_T) <= N / (Omega p_cam gamma),
// so the light tracer dominates a path once N / Omega exceeds gamma p_cam
// (photon_budget.h picks N from that).
#pragma once

#include <cstdint>
#include <vector>

#include "client/render/camera.h"
#include "common/geometry/vec.h"

namespace caustics::render {

enum class MisHeuristic { balance, power };

// Returns the weight of the technique with density `own` against `other` (both >= 0):
// own / (own + other) (balance) or own^2 / (own^2 + other^2) (power). 1 when other is 0
// (the technique is alone), 0 when own is 0 and other is not; non-finite densities are
// handled as limits (an infinite density takes all the weight).
double mis_weight(double own, double other, MisHeuristic heuristic);

// Returns p_cam(x): the area density per pass, on the plane with unit normal `normal`
// through x, of the camera sample of the pixel that sees x (see the file comment);
// 0 when x is not strictly in front of the eye.
double camera_area_density(const Camera& camera, const Vec3& x, const Vec3& normal);

// Returns p_L = photons_per_sr * branch_probability * irradiance: the area density per
// pass of the light tracer for a path with generalized geometric term `irradiance`
// (dw_L / dA_x), photons_per_sr = N / Omega of its light.
double photon_area_density(double photons_per_sr, double branch_probability,
                           double irradiance);

// Returns w_B of one path: mis_weight(p_cam P_T, N/Omega q E) (the camera side).
double bounded_path_weight(MisHeuristic heuristic, double camera_density, double probability,
                           double photons_per_sr, double branch_probability,
                           double irradiance);
// Returns w_L of one path: mis_weight(N/Omega q E, p_cam P_T) (the photon side).
double photon_path_weight(MisHeuristic heuristic, double camera_density, double probability,
                          double photons_per_sr, double branch_probability,
                          double irradiance);

// What auto mode's camera side needs to weight its paths (IntegratorOptions::mis).
struct MisOptions {
    MisHeuristic heuristic = MisHeuristic::balance;
    // The camera the image is rendered with (not owned; outlives the integrator). Null:
    // no MIS (the bounded side keeps weight 1; for irradiance maps).
    const Camera* camera = nullptr;
    // N_l / Omega_l per point light: photons per pass per steradian of its emission
    // cone (0: the light traces no photons). Must match the light tracer and the
    // RenderSettings::photons_per_pass of the render.
    std::vector<double> photons_per_sr;
    // True when the light tracer also traces the area lights' photons (their chains are
    // in its covered list). Area lights have no bounds yet, so auto mode splits them
    // cleanly instead of weighting: directly seen area-light caustics come from the
    // photons alone (weight 1), those behind a specular vertex from the camera side.
    bool area_photons = false;
};

// Returns N / Omega per light for `photons` photons per light per pass and the cones'
// solid angles (0 for a light without a cone).
std::vector<double> photons_per_steradian(std::uint64_t photons,
                                          const std::vector<double>& solid_angles);

}  // namespace caustics::render
