// SPDX-License-Identifier: Apache-2.0
#include "common/util/huge_buffer.h"

#include <sys/mman.h>

#include <cstdint>
#include <new>

namespace caustics::detail {
namespace {

constexpr std::size_t k_huge_page = std::size_t{2} << 20;

}  // namespace

void* huge_allocate(std::size_t bytes, std::size_t* mapped) {
    *mapped = 0;
    if (bytes < k_huge_page)
        return ::operator new(bytes);
    // Map one huge page more than needed and trim both ends to a 2 MiB boundary.
    const std::size_t rounded = (bytes + k_huge_page - 1) / k_huge_page * k_huge_page;
    const std::size_t total = rounded + k_huge_page;
    void* raw = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                     -1, 0);
    if (raw == MAP_FAILED)
        throw std::bad_alloc();
    const auto base = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (base + k_huge_page - 1) / k_huge_page * k_huge_page;
    if (aligned > base)
        munmap(raw, aligned - base);
    const std::uintptr_t end = base + total, used_end = aligned + rounded;
    if (end > used_end)
        munmap(reinterpret_cast<void*>(used_end), end - used_end);
    void* p = reinterpret_cast<void*>(aligned);
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // a hint: ignored where THP is off
    *mapped = rounded;
    return p;
}

void huge_release(void* p, std::size_t /*bytes*/, std::size_t mapped) {
    if (mapped > 0)
        munmap(p, mapped);
    else
        ::operator delete(p);
}

}  // namespace caustics::detail
