// SPDX-License-Identifier: Apache-2.0
// Direct light from area lights at a diffuse point (soft shadows), by light sampling:
// one point y per light, uniform by area (area_light.h), and
//   E_direct(x) ~= L cos_x cos_l A / |y - x|^2 V(x, y)
// (the irradiance of the point light L cos_l dA at y, divided by the pdf 1 / A).
//
// No double counting (a clean split, no MIS): camera paths end at their first diffuse
// vertex (integrator.h), so emission is added only where a camera path meets an emitter
// before any diffuse vertex (through any number of specular vertices:
// nearest_emitter); light reaching a diffuse vertex straight from an emitter comes only
// from this light sampling, and light through specular chains only from the caustic
// estimators (or, in lighttrace mode, from photons). No path is reached two ways.
#pragma once

#include "client/render/embree_scene.h"
#include "client/render/sample_rng.h"
#include "client/render/bsdf.h"
#include "common/scene/scene.h"

namespace caustics::render {

// Returns the direct irradiance (W/m^2 per channel) from all area lights at x with unit
// normal n, arriving on the side `side` (+1: the normal's side, -1: the other). Draws two
// uniforms per area light. Thread-safe.
Spectrum area_direct_irradiance(const scene::Scene& scene, const EmbreeScene& embree,
                                const Vec3& x, const Vec3& n, double side, SampleRng& rng);

}  // namespace caustics::render
