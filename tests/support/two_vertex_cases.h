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

// A random configuration of chain c with a path through it: T1 (random shape, size ~1,
// corner shading normals within max_normal_deg of the face normal, randomly one of the
// two orientations at T vertices), a light, T2 placed across the traced ray of a random
// point of T1 (its plane within 70 deg of facing the ray) and a receiver across the ray
// after T2 (one-sided, facing it). Returns false when the drawn point has no defined
// trace (TIR, ...); the caller draws again. u1, v1: the point the construction used.
bool random_two_vertex_setup(std::mt19937_64& rng, TwoChain c, Real ior, TwoVertexSetup& setup,
                             Real& u1, Real& v1, Real max_normal_deg = 60.0);

}  // namespace caustics::testing
