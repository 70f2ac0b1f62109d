// SPDX-License-Identifier: Apache-2.0
// TupleSpace: global u32 ids for the (object, triangle) pairs a table's tuples refer to.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "common/util/result.h"

namespace caustics::table {

// "No second triangle": the tuple2 of one-bounce entries in memory.
inline constexpr std::uint32_t k_no_tuple = std::numeric_limits<std::uint32_t>::max();

// One specular object of the scene: its object id (CONTRACT.md: 0-based order in the
// scene's `objects` array) and its triangle count (after fan triangulation).
struct TupleObject {
    std::uint32_t object = 0;
    std::uint32_t triangle_count = 0;

    friend bool operator==(const TupleObject&, const TupleObject&) = default;
};

// A decoded tuple id.
struct TupleRef {
    std::uint32_t object = 0;
    std::uint32_t triangle = 0;

    friend bool operator==(const TupleRef&, const TupleRef&) = default;
};

// The specular triangles a table covers. Objects are listed by strictly increasing object
// id; object k's triangles get the ids offset[k] .. offset[k] + triangle_count - 1, with
// offset[k] the sum of the earlier counts (prefix offsets). Ids are dense in [0, size()).
// The total is below k_no_tuple, so k_no_tuple is never a valid id.
class TupleSpace {
  public:
    // An empty space (no tuple): size() == 0.
    TupleSpace() = default;
    // CHECKs that `objects` is valid (see make); for lists the program built itself.
    explicit TupleSpace(std::vector<TupleObject> objects);

    // Returns the space, or invalid_argument when object ids are not strictly increasing
    // or the total triangle count reaches k_no_tuple. Objects with 0 triangles are
    // allowed.
    static Result<TupleSpace> make(std::vector<TupleObject> objects);

    // Returns the number of ids (total triangle count).
    std::uint32_t size() const { return m_size; }
    std::span<const TupleObject> objects() const { return m_objects; }

    // Returns the id of (object, triangle); CHECKs that the pair is in the space.
    std::uint32_t encode(std::uint32_t object, std::uint32_t triangle) const;
    // Returns the id of (object, triangle), or nullopt when the pair is not in the space.
    std::optional<std::uint32_t> try_encode(std::uint32_t object,
                                            std::uint32_t triangle) const;
    // Returns the (object, triangle) of `id`; CHECKs id < size().
    TupleRef decode(std::uint32_t id) const;

    friend bool operator==(const TupleSpace& a, const TupleSpace& b) {
        return a.m_objects == b.m_objects;
    }

  private:
    std::vector<TupleObject> m_objects;
    std::vector<std::uint32_t> m_offsets; // m_offsets[k] = first id of object k
    std::uint32_t m_size = 0;
};

} // namespace caustics::table
