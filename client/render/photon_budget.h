// SPDX-License-Identifier: Apache-2.0
// The photon budget of `--mode auto` (issue 11): how many photons per light per pass the
// light tracer adds to the bounded camera-side estimate, from what is known before
// rendering. A pilot of one ray through each pixel centre (nothing shaded, not part of
// the estimate, so the choice cannot bias it) finds the pixels that see a receiver of a
// covered chain directly and their mean camera density p_cam (mis_weights.h). Then
//
//   N = round(k * n_seen),   k = k_auto_photons_per_seen_pixel,
//
// and N = 0 (bounded alone) when no pixel sees such a receiver: the light tracer only
// helps caustics the camera sees directly. k = 16 is the measured equal-time choice
// (RGB relMSE) on plane1k and examples/mixed among k = 1, 4, 16, 64 (docs/PERFORMANCE.md,
// "Auto mode"); the balance point of the two techniques, where N / Omega = gamma p_cam
// (mis_weights.h), is reported with it. --photons N overrides the budget.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/light_tracer.h"
#include "common/scene/scene.h"

namespace caustics::render {

// Photons per pass per pixel that sees a covered receiver directly (see the header).
inline constexpr double k_auto_photons_per_seen_pixel = 16.0;

// What the pilot saw.
struct PilotView {
    std::size_t pixels = 0;       // the image's pixels
    std::size_t seen = 0;         // of those, centre rays whose first hit is a receiver
                                  // of a covered chain (front side, or two-sided)
    double mean_density = 0.0;    // mean p_cam(x) over the seen pixels (1/m^2)
};

// Traces the pilot rays (on one thread: about a microsecond per pixel).
PilotView pilot_view(const scene::Scene& scene, const EmbreeScene& embree,
                     const Camera& camera, const std::vector<CoveredChain>& covered);

// Returns N, the auto-mode photons per light per pass for `pilot` (see the header),
// at most k_max (the light tracer's limit).
std::uint64_t auto_photon_budget(const PilotView& pilot, std::uint64_t k_max);

// Returns gamma Omega p_cam: the N at which the two techniques' densities are equal for
// unsaturated tuples with E = B (reported by --stats; mis_weights.h).
double balanced_photon_count(const PilotView& pilot, double gamma, double solid_angle);

}  // namespace caustics::render
