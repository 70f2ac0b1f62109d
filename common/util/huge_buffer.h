// SPDX-License-Identifier: Apache-2.0
// HugeBuffer: an uninitialized array of a trivially copyable type for large transient
// data (the table builder's contribution blocks and regrouping buffer). From 2 MiB on it
// is an anonymous mapping aligned to 2 MiB and advised MADV_HUGEPAGE, so that first
// touching it costs one page fault per 2 MiB instead of one per 4 KiB (on a virtual
// machine a fault costs several microseconds: issue 16 measured 11 % of a precompute in
// faults); smaller buffers come from operator new. Nothing is zeroed.
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

namespace caustics {

namespace detail {
// Returns `bytes` (> 0) of memory for HugeBuffer, aligned for any type; nullptr-free:
// throws std::bad_alloc when the memory cannot be had. *mapped tells release() how.
void* huge_allocate(std::size_t bytes, std::size_t* mapped);
void huge_release(void* p, std::size_t bytes, std::size_t mapped);
}  // namespace detail

template <typename T>
class HugeBuffer {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

  public:
    HugeBuffer() = default;
    explicit HugeBuffer(std::size_t count) : m_count(count) {
        if (count > 0)
            m_data = static_cast<T*>(detail::huge_allocate(count * sizeof(T), &m_mapped));
    }
    ~HugeBuffer() { reset(); }
    HugeBuffer(HugeBuffer&& o) noexcept
        : m_data(std::exchange(o.m_data, nullptr)), m_count(std::exchange(o.m_count, 0)),
          m_mapped(std::exchange(o.m_mapped, 0)) {}
    HugeBuffer& operator=(HugeBuffer&& o) noexcept {
        if (this != &o) {
            reset();
            m_data = std::exchange(o.m_data, nullptr);
            m_count = std::exchange(o.m_count, 0);
            m_mapped = std::exchange(o.m_mapped, 0);
        }
        return *this;
    }
    HugeBuffer(const HugeBuffer&) = delete;
    HugeBuffer& operator=(const HugeBuffer&) = delete;

    void reset() {
        if (m_data)
            detail::huge_release(m_data, m_count * sizeof(T), m_mapped);
        m_data = nullptr;
        m_count = 0;
        m_mapped = 0;
    }

    T* data() { return m_data; }
    const T* data() const { return m_data; }
    std::size_t size() const { return m_count; }
    T& operator[](std::size_t k) { return m_data[k]; }
    const T& operator[](std::size_t k) const { return m_data[k]; }

  private:
    T* m_data = nullptr;
    std::size_t m_count = 0;
    std::size_t m_mapped = 0;  // bytes mapped (0: from operator new)
};

}  // namespace caustics
