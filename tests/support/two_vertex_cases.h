// SPDX-License-Identifier: Apache-2.0
// Seeded random two-vertex configurations for the map and solver tests, and conversions
// from the oracle's types to the solver's.
#pragma once

#include <cstdint>
#include <random>

#include "common/solve/two_vertex_map.h"
#include "tests/support/two_vertex_oracle.h"

namespace caustics::testing {

// The four chains, light side first.
enum class TwoChain { RR, RT, TR, TT };
const char* two_chain_name(TwoChain c);
SpecularEvent first_event(TwoChain c);
SpecularEvent second_event(TwoChain c);

bounds::SpecularTriangle to_solver(const SpecularTriangle& t);
solve::ChainVertex to_solver(const OracleVertex& v);

// A random configuration of chain c with a path through it. T1: random shape, radius
// 0.12-0.36 about the origin; T2: radius 0.06-0.6, placed across the traced ray of a
// random point (u1, v1) of T1 at distance 0.6-2.5, its plane within 70 deg of facing the
// ray; the receiver (sides 2-6, one-sided, facing the ray) 1-3 further along. Corner
// shading normals lie within max_normal_deg of the face normal: a common tilt within
// max_normal_deg - corner_spread_deg, each corner within corner_spread_deg of it
// (corner_spread_deg = max_normal_deg: independent corners, extreme curvature). At T
// vertices the light / ray comes from either side. Returns false when the drawn point
// has no admissible trace (TIR, wrong side, ...); the caller draws again.
bool random_two_vertex_setup(std::mt19937_64& rng, TwoChain c, Real ior, TwoVertexSetup& setup,
                             Real& u1, Real& v1, Real max_normal_deg = 60.0,
                             Real corner_spread_deg = 10.0);

}  // namespace caustics::testing
