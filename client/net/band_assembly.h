// SPDX-License-Identifier: Apache-2.0
// BandAssembly: the one reassembly of a StreamTable answer (caustics.v1.TableBand
// messages) into the serialized table, for the worker's fetch and caustics-cache's
// inspection read alike: every band must name the requested key, agree with the first
// band's count and size, and continue exactly where the bytes end, so a stream that
// breaks off resumes at next_band() (internal to client/net; includes generated code).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caustics/v1/cache_service.pb.h"
#include "common/table/table.h"

namespace caustics::net {

class BandAssembly {
  public:
    // Reassembles the table `key`, refusing an announced size above `max_bytes`.
    BandAssembly(const table::TableKey& key, std::uint64_t max_bytes);

    // Appends `band`. Returns "" when it fits, else what is wrong (another table's key,
    // an announced size of 0 bands or above max_bytes, a band out of order or
    // inconsistent with the first); the assembly is unchanged then.
    std::string accept(const v1::TableBand& band);

    // Returns the index of the band to ask for next (first_band of a resumed stream).
    std::uint32_t next_band() const { return m_next; }
    // Returns the announced band count (0 until the first band arrived).
    std::uint32_t band_count() const { return m_count; }
    // Returns whether every announced band arrived (and with them every byte).
    bool complete() const { return m_count > 0 && m_next == m_count && m_bytes.size() == m_total; }
    // Returns the bytes so far.
    const std::vector<std::uint8_t>& bytes() const { return m_bytes; }
    // Returns the announced total size.
    std::uint64_t total_bytes() const { return m_total; }

  private:
    std::string m_key;  // the 16 key bytes as the bands carry them
    std::uint64_t m_max_bytes;
    std::vector<std::uint8_t> m_bytes;
    std::uint32_t m_next = 0;
    std::uint32_t m_count = 0;  // 0 until the first band arrives
    std::uint64_t m_total = 0;
};

}  // namespace caustics::net
