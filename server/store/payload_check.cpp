// SPDX-License-Identifier: Apache-2.0
#include "server/store/payload_check.h"

#include <cstring>
#include <string>

#include "common/table/table_io.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::store {
namespace {

// Little-endian reads with a bounds check (the payload may be anything).
class PrefixReader {
  public:
    explicit PrefixReader(std::span<const std::uint8_t> bytes) : m_bytes(bytes) {}
    bool u32(std::uint32_t& out) { return read(out, 4); }
    bool u64(std::uint64_t& out) { return read(out, 8); }
    bool bytes(std::uint8_t* out, std::size_t n) {
        if (m_bytes.size() - m_pos < n)
            return false;
        std::memcpy(out, m_bytes.data() + m_pos, n);
        m_pos += n;
        return true;
    }
    bool skip(std::uint64_t n) {
        if (m_bytes.size() - m_pos < n)
            return false;
        m_pos += static_cast<std::size_t>(n);
        return true;
    }

  private:
    template <typename T> bool read(T& out, std::size_t n) {
        if (m_bytes.size() - m_pos < n)
            return false;
        out = 0;
        for (std::size_t b = 0; b < n; ++b)
            out |= static_cast<T>(static_cast<T>(m_bytes[m_pos + b]) << (8 * b));
        m_pos += n;
        return true;
    }
    std::span<const std::uint8_t> m_bytes;
    std::size_t m_pos = 0;
};

std::string mismatch(const char* field, std::uint64_t row, std::uint64_t payload) {
    return std::string(field) + " is " + std::to_string(payload) + " in the payload but " +
           std::to_string(row) + " in the row";
}

}  // namespace

Result<PayloadHeader> read_payload_header(std::span<const std::uint8_t> payload) {
    // table := magic version header_size header ...;
    // header := chain light receiver res key tuple_space parameters entry_count
    static constexpr char k_magic[8] = {'C', 'A', 'U', 'S', 'T', 'B', 'L', '1'};
    PrefixReader in(payload);
    std::uint8_t magic[8];
    if (!in.bytes(magic, 8) || std::memcmp(magic, k_magic, 8) != 0)
        return fail(ErrorCode::invalid_argument, "table payload: bad magic");
    PayloadHeader h;
    std::uint32_t header_size = 0, objects = 0, params = 0;
    const bool ok = in.u32(h.format_version) && in.u32(header_size) && in.u32(h.chain) &&
                    in.u32(h.light) && in.u32(h.receiver) && in.u32(h.res) &&
                    in.bytes(h.key.data(), h.key.size()) && in.u32(objects) &&
                    in.skip(std::uint64_t{objects} * 8) && in.u32(params) &&
                    in.skip(params) && in.u64(h.entries);
    if (!ok)
        return fail(ErrorCode::invalid_argument, "table payload: truncated header");
    return h;
}

std::uint64_t payload_checksum(std::span<const std::uint8_t> bytes) {
    return XXH3_64bits(bytes.data(), bytes.size());
}

VerifyResult check_payload_integrity(const TableRecord& row,
                                     std::span<const std::uint8_t> payload) {
    VerifyResult result;
    result.key = row.key;
    auto verdict = [&](VerifyStatus status, std::string message) {
        result.status = status;
        result.message = std::move(message);
        return result;
    };
    if (row.format_version > table::k_table_format_version)
        return verdict(VerifyStatus::format_newer,
                       "row format version " + std::to_string(row.format_version) +
                           " is newer than this program's " +
                           std::to_string(table::k_table_format_version));
    if (payload.size() != row.payload_bytes)
        return verdict(VerifyStatus::size_mismatch,
                       "payload has " + std::to_string(payload.size()) + " bytes, row says " +
                           std::to_string(row.payload_bytes));
    const std::uint64_t sum = payload_checksum(payload);
    if (sum != row.checksum)
        return verdict(VerifyStatus::checksum_mismatch, "payload XXH3-64 differs from the row");
    auto header = read_payload_header(payload);
    if (header && header->format_version > table::k_table_format_version)
        return verdict(VerifyStatus::format_newer,
                       "payload format version " + std::to_string(header->format_version) +
                           " is newer than this program's " +
                           std::to_string(table::k_table_format_version));
    return result;
}

VerifyResult check_payload(const TableRecord& row, std::span<const std::uint8_t> payload,
                           std::optional<table::Table>* decoded) {
    VerifyResult result = check_payload_integrity(row, payload);
    if (result.status != VerifyStatus::ok)
        return result;
    auto verdict = [&](VerifyStatus status, std::string message) {
        result.status = status;
        result.message = std::move(message);
        return result;
    };
    auto table = table::deserialize(payload);
    if (!table)
        return verdict(VerifyStatus::undecodable, table.error().message);
    const table::TableHeader& th = table->header();
    std::string diff;
    if (th.key != row.key)
        diff = "key differs from the row";
    else if (th.chain != row.chain)
        diff = mismatch("chain", static_cast<std::uint64_t>(row.chain),
                        static_cast<std::uint64_t>(th.chain));
    else if (th.light != row.light)
        diff = mismatch("light", row.light, th.light);
    else if (th.receiver != row.receiver)
        diff = mismatch("receiver", row.receiver, th.receiver);
    else if (th.res != row.res)
        diff = mismatch("res", row.res, th.res);
    else if (table->entry_count() != row.entries)
        diff = mismatch("entries", row.entries, table->entry_count());
    else if (table->format_version() != row.format_version)
        diff = mismatch("format_version", row.format_version, table->format_version());
    if (!diff.empty())
        return verdict(VerifyStatus::header_mismatch, diff);
    if (decoded)
        *decoded = std::move(*table);
    return result;
}

} // namespace caustics::store
