// SPDX-License-Identifier: Apache-2.0
// Helpers of the two-bounce light tracer tests: covered chains of one kind, photon
// landing counts, JSON numbers, a scratch directory for generated meshes.
#pragma once

#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "client/render/embree_scene.h"
#include "client/render/light_tracer.h"
#include "client/render/sample_rng.h"
#include "common/scene/effects.h"
#include "common/scene/scene.h"

namespace caustics::render::two_bounce_testing {

// Returns the entries of `covered` with chain `chain`.
inline std::vector<CoveredChain> chains_of(const std::vector<CoveredChain>& covered,
                                           scene::Chain chain) {
    std::vector<CoveredChain> out;
    for (const CoveredChain& c : covered)
        if (c.chain == chain)
            out.push_back(c);
    return out;
}

inline std::string g17(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

inline std::string json_vec(const Vec3& v) {
    return "[" + g17(v.x) + ", " + g17(v.y) + ", " + g17(v.z) + "]";
}

// Counts the photons of light 0 that land on receiver 0 (of `photons` emitted) after
// chain `chain` (covered_chains(sc) restricted to it, which must be there).
inline std::uint64_t landed(const scene::Scene& sc, scene::Chain chain, std::uint64_t photons,
                            std::uint64_t seed) {
    const std::vector<CoveredChain> only = chains_of(covered_chains(sc), chain);
    EXPECT_EQ(only.size(), 1u) << scene::describe(sc.effects);
    auto embree = EmbreeScene::build(sc);
    if (!embree) {
        ADD_FAILURE() << embree.error().message;
        return 0;
    }
    auto lt = LightTracer::create(sc, *embree, only);
    if (!lt) {
        ADD_FAILURE() << lt.error().message;
        return 0;
    }
    std::uint64_t count = 0;
    SampleRng rng(seed, 0, 0);
    for (std::uint64_t k = 0; k < photons; ++k)
        count += lt->trace_photon(0, photons, rng, nullptr).has_value();
    return count;
}

// A scratch directory for generated meshes (removed with the object).
struct ScratchDir {
    ScratchDir() {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "two_bounce_lt.XXXXXX").string();
        if (!::mkdtemp(pattern.data()))
            throw std::runtime_error("mkdtemp failed");
        path = pattern;
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::filesystem::path path;
};

}  // namespace caustics::render::two_bounce_testing
