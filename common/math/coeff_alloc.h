// SPDX-License-Identifier: Apache-2.0
// Internal: a std::allocator replacement for coefficient vectors that keeps a small
// per-thread cache of freed blocks in power-of-two size classes, so the many short-lived
// polynomials of the bounder do not go through malloc/free each time. Blocks come from
// ::operator new; a block freed on another thread simply joins that thread's cache.
#pragma once

#include <cstddef>
#include <new>

namespace caustics::math::detail {

void* coeff_allocate(std::size_t bytes);
void coeff_deallocate(void* p, std::size_t bytes) noexcept;

template <typename T>
struct CoeffAllocator {
    using value_type = T;
    CoeffAllocator() = default;
    template <typename U>
    CoeffAllocator(const CoeffAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(coeff_allocate(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { coeff_deallocate(p, n * sizeof(T)); }
    template <typename U>
    bool operator==(const CoeffAllocator<U>&) const noexcept { return true; }
};

}  // namespace caustics::math::detail
