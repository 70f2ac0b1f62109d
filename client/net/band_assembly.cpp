// SPDX-License-Identifier: Apache-2.0
#include "client/net/band_assembly.h"

#include "proto/codec/plan_codec.h"

namespace caustics::net {

BandAssembly::BandAssembly(const table::TableKey& key, std::uint64_t max_bytes)
    : m_key(codec::key_bytes(key)), m_max_bytes(max_bytes) {}

std::string BandAssembly::accept(const v1::TableBand& band) {
    if (band.table_key() != m_key)
        return "a band of another table arrived";
    const bool first = m_count == 0;  // the first band announces count and size
    if (first && (band.band_count() == 0 || band.total_bytes() > m_max_bytes))
        return "the server announced " + std::to_string(band.band_count()) + " bands, " +
               std::to_string(band.total_bytes()) + " bytes";
    const std::uint32_t count = first ? band.band_count() : m_count;
    const std::uint64_t total = first ? band.total_bytes() : m_total;
    if (band.band_count() != count || band.total_bytes() != total ||
        band.band_index() != m_next || band.offset() != m_bytes.size() ||
        band.data().size() > total - m_bytes.size() || (band.data().empty() && total > 0))
        return "band " + std::to_string(band.band_index()) +
               " is out of order or inconsistent (expected band " + std::to_string(m_next) +
               " at offset " + std::to_string(m_bytes.size()) + ")";
    if (first) {
        m_count = count;
        m_total = total;
        m_bytes.reserve(total);
    }
    m_bytes.insert(m_bytes.end(), band.data().begin(), band.data().end());
    ++m_next;
    return {};
}

}  // namespace caustics::net
