// SPDX-License-Identifier: Apache-2.0
// TupleSpace: prefix offsets, encode by binary search on object ids, decode on offsets.
#include "common/table/tuple_space.h"

#include <algorithm>
#include <string>

#include "common/util/check.h"

namespace caustics::table {

Result<TupleSpace> TupleSpace::make(std::vector<TupleObject> objects) {
    std::uint64_t total = 0;
    for (std::size_t k = 0; k < objects.size(); ++k) {
        if (k > 0 && objects[k].object <= objects[k - 1].object)
            return fail(ErrorCode::invalid_argument,
                        "tuple space: object ids must be strictly increasing (object " +
                            std::to_string(objects[k].object) + " after " +
                            std::to_string(objects[k - 1].object) + ")");
        total += objects[k].triangle_count;
        if (total >= k_no_tuple)
            return fail(ErrorCode::invalid_argument,
                        "tuple space: more than 2^32 - 2 triangles");
    }
    TupleSpace space;
    space.m_offsets.reserve(objects.size());
    std::uint32_t offset = 0;
    for (const TupleObject& o : objects) {
        space.m_offsets.push_back(offset);
        offset += o.triangle_count;
    }
    space.m_size = offset;
    space.m_objects = std::move(objects);
    return space;
}

TupleSpace::TupleSpace(std::vector<TupleObject> objects) {
    Result<TupleSpace> space = make(std::move(objects));
    CAUSTICS_CHECK(space.has_value());
    *this = std::move(*space);
}

std::optional<std::uint32_t> TupleSpace::try_encode(std::uint32_t object,
                                                    std::uint32_t triangle) const {
    auto it = std::lower_bound(
        m_objects.begin(), m_objects.end(), object,
        [](const TupleObject& o, std::uint32_t id) { return o.object < id; });
    if (it == m_objects.end() || it->object != object || triangle >= it->triangle_count)
        return std::nullopt;
    return m_offsets[static_cast<std::size_t>(it - m_objects.begin())] + triangle;
}

std::uint32_t TupleSpace::encode(std::uint32_t object, std::uint32_t triangle) const {
    std::optional<std::uint32_t> id = try_encode(object, triangle);
    CAUSTICS_CHECK(id.has_value());
    return *id;
}

TupleRef TupleSpace::decode(std::uint32_t id) const {
    CAUSTICS_CHECK(id < m_size);
    // The last object whose first id is <= id; objects with 0 triangles share their
    // offset with the next one, and upper_bound skips past them.
    auto it = std::upper_bound(m_offsets.begin(), m_offsets.end(), id);
    auto k = static_cast<std::size_t>(it - m_offsets.begin()) - 1;
    return TupleRef{m_objects[k].object, id - m_offsets[k]};
}

} // namespace caustics::table
