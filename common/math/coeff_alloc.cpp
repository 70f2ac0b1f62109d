// SPDX-License-Identifier: Apache-2.0
// Per-thread size-class cache behind CoeffAllocator (see coeff_alloc.h).
#include "common/math/coeff_alloc.h"

namespace caustics::math::detail {
namespace {

// Classes hold blocks of 2^(c + k_min_shift) bytes; larger requests bypass the cache.
constexpr int k_min_shift = 6;  // 64 bytes
constexpr int k_classes = 10;   // up to 32 KiB
constexpr int k_per_class = 32;

// Trivially destructible, so it stays usable while other thread_locals and statics
// are destroyed; the Reaper below empties it at thread exit and marks it closed.
struct Cache {
    void* blocks[k_classes][k_per_class];
    int count[k_classes];
    bool closed;
};
thread_local constinit Cache t_cache{};

struct Reaper {
    ~Reaper() {
        t_cache.closed = true;
        for (int c = 0; c < k_classes; ++c)
            while (t_cache.count[c] > 0) ::operator delete(t_cache.blocks[c][--t_cache.count[c]]);
    }
};

// Size class of a request, or -1 if it is too large.
int size_class(std::size_t bytes) {
    int c = 0;
    std::size_t cap = std::size_t{1} << k_min_shift;
    while (cap < bytes) {
        cap <<= 1;
        if (++c >= k_classes) return -1;
    }
    return c;
}

}  // namespace

void* coeff_allocate(std::size_t bytes) {
    const int c = size_class(bytes);
    if (c < 0) return ::operator new(bytes);
    Cache& k = t_cache;
    if (k.count[c] > 0) return k.blocks[c][--k.count[c]];
    thread_local Reaper reaper;  // registered on the first cached-class allocation
    (void)reaper;
    return ::operator new(std::size_t{1} << (c + k_min_shift));
}

void coeff_deallocate(void* p, std::size_t bytes) noexcept {
    const int c = size_class(bytes);
    Cache& k = t_cache;
    if (c < 0 || k.closed || k.count[c] >= k_per_class) {
        ::operator delete(p);
        return;
    }
    k.blocks[c][k.count[c]++] = p;
}

}  // namespace caustics::math::detail
