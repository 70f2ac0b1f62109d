// SPDX-License-Identifier: Apache-2.0
// Internal helpers for row-major tensors: row iteration without offset tables and a
// small vector with inline storage (avoids heap traffic in the hot paths).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "common/math/polynomial.h"

namespace caustics::math::detail {

// Calls f(src_offset, dst_offset, length) for every row (fixed exponents of all but the
// last variable) of a row-major tensor of shape `src`, in storage order: src_offset is
// the row's start in that tensor, dst_offset the start of the same exponents in a
// tensor with strides `dst` (whose last stride must be 1), length = src[n-1] + 1.
template <typename F>
void for_each_row(int num_vars, const Degrees& src,
                  const std::array<std::size_t, k_max_vars>& dst, F&& f) {
    const int last = num_vars - 1;
    const std::size_t len = static_cast<std::size_t>(src[last]) + 1;
    std::array<int, k_max_vars> idx{};
    std::size_t off = 0, at = 0;
    for (;;) {
        f(at, off, len);
        at += len;
        // Odometer increment over variables 0 .. last-1, last-1 fastest.
        int v = last - 1;
        for (; v >= 0; --v) {
            if (idx[v] < src[v]) {
                ++idx[v];
                off += dst[v];
                break;
            }
            off -= static_cast<std::size_t>(idx[v]) * dst[v];
            idx[v] = 0;
        }
        if (v < 0) return;
    }
}

// A push-only vector keeping up to N elements inline.
template <typename T, std::size_t N>
class SmallVector {
public:
    void push(const T& v) {
        if (m_size < N) {
            m_inline[m_size] = v;
        } else {
            if (m_size == N) m_heap.assign(m_inline.begin(), m_inline.end());
            m_heap.push_back(v);
        }
        ++m_size;
    }
    std::size_t size() const { return m_size; }
    const T& operator[](std::size_t i) const { return m_size <= N ? m_inline[i] : m_heap[i]; }

private:
    std::array<T, N> m_inline{};
    std::vector<T> m_heap;
    std::size_t m_size = 0;
};

}  // namespace caustics::math::detail
