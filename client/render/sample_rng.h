// SPDX-License-Identifier: Apache-2.0
// SampleRng: counter-based random numbers. The k-th value drawn for (seed, stream,
// sample) is a pure function of those four integers, so a render is the same for any
// thread count, tile split or scheduling order (pbrt's Sampler.ConsistentValues).
// Streams: pixel index y * width + x for camera samples, cell index for irradiance maps,
// photon-batch index for light tracing.
#pragma once

#include <cstdint>

namespace caustics::render {

class SampleRng {
public:
    SampleRng(std::uint64_t seed, std::uint64_t stream, std::uint64_t sample)
        : m_key(mix(mix(mix(seed ^ 0x9e3779b97f4a7c15ull) ^ stream) ^ sample)) {}

    // Returns the next 64 random bits (SplitMix64 finalizer of key + counter).
    std::uint64_t next_u64() { return mix(m_key + 0x9e3779b97f4a7c15ull * ++m_counter); }

    // Returns a uniform double in [0, 1) with 53 random bits (what CellSampler needs).
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

private:
    // SplitMix64 output function (Steele, Lea, Flood 2014).
    static std::uint64_t mix(std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }

    std::uint64_t m_key;
    std::uint64_t m_counter = 0;
};

}  // namespace caustics::render
