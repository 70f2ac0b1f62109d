// SPDX-License-Identifier: Apache-2.0
// Table serialization: little-endian writer, bounds-checked reader, XXH3-64 checksum.
#include "common/table/table_io.h"

#include <bit>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "common/util/check.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::table {

namespace {

constexpr char k_magic[8] = {'C', 'A', 'U', 'S', 'T', 'B', 'L', '1'};
constexpr std::size_t k_prefix_size = 16; // magic, version, header_size
constexpr std::uint32_t k_chain_count = 6;

// Appends little-endian values.
class Writer {
  public:
    explicit Writer(std::vector<std::uint8_t>& out) : m_out(out) {}
    template <typename T> void put(T value) {
        if constexpr (std::is_same_v<T, float>) {
            put(std::bit_cast<std::uint32_t>(value));
        } else {
            for (std::size_t b = 0; b < sizeof(T); ++b)
                m_out.push_back(static_cast<std::uint8_t>(value >> (8 * b)));
        }
    }
    template <typename T> void put_array(std::span<const T> values) {
        if constexpr (std::endian::native == std::endian::little) {
            const std::size_t at = m_out.size();
            m_out.resize(at + values.size_bytes());
            if (!values.empty())
                std::memcpy(m_out.data() + at, values.data(), values.size_bytes());
        } else {
            for (T value : values)
                put(value);
        }
    }
    void put_bytes(const void* data, std::size_t size) {
        const auto* p = static_cast<const std::uint8_t*>(data);
        m_out.insert(m_out.end(), p, p + size);
    }

  private:
    std::vector<std::uint8_t>& m_out;
};

// Reads little-endian values; every read checks the remaining length first.
class Reader {
  public:
    explicit Reader(std::span<const std::uint8_t> bytes) : m_bytes(bytes) {}
    std::size_t remaining() const { return m_bytes.size() - m_pos; }
    template <typename T> bool get(T& value) {
        if (remaining() < sizeof(T))
            return false;
        if constexpr (std::is_same_v<T, float>) {
            std::uint32_t bits = 0;
            get(bits);
            value = std::bit_cast<float>(bits);
        } else {
            value = 0;
            for (std::size_t b = 0; b < sizeof(T); ++b)
                value |= static_cast<T>(static_cast<T>(m_bytes[m_pos++]) << (8 * b));
        }
        return true;
    }
    // Reads `count` values; the caller has checked that the bytes are there.
    template <typename T> std::vector<T> get_array(std::size_t count) {
        std::vector<T> values(count);
        if constexpr (std::endian::native == std::endian::little) {
            if (count > 0)
                std::memcpy(values.data(), m_bytes.data() + m_pos, count * sizeof(T));
            m_pos += count * sizeof(T);
        } else {
            for (T& value : values)
                get(value);
        }
        return values;
    }
    bool get_bytes(void* data, std::size_t size) {
        if (remaining() < size)
            return false;
        if (size > 0)
            std::memcpy(data, m_bytes.data() + m_pos, size);
        m_pos += size;
        return true;
    }

  private:
    std::span<const std::uint8_t> m_bytes;
    std::size_t m_pos = 0;
};

tl::unexpected<Error> invalid(std::string message) {
    return fail(ErrorCode::invalid_argument, "table: " + std::move(message));
}

// Parses `header` (exactly header_size bytes); sets entry_count.
Result<TableHeader> parse_header(std::span<const std::uint8_t> bytes,
                                 std::uint64_t& entry_count) {
    Reader in(bytes);
    TableHeader header;
    std::uint32_t chain = 0, object_count = 0, parameters_size = 0;
    if (!in.get(chain) || !in.get(header.light) || !in.get(header.receiver) ||
        !in.get(header.res) || !in.get_bytes(header.key.data(), header.key.size()) ||
        !in.get(object_count))
        return invalid("truncated header");
    if (chain >= k_chain_count)
        return invalid("unknown chain code " + std::to_string(chain));
    header.chain = static_cast<Chain>(chain);
    if (header.res < 1 || header.res > k_max_table_res)
        return invalid("res " + std::to_string(header.res) + " is outside [1, " +
                       std::to_string(k_max_table_res) + "]");
    if (object_count > in.remaining() / 8)
        return invalid("truncated header (tuple space)");
    std::vector<TupleObject> objects(object_count);
    for (TupleObject& o : objects) {
        in.get(o.object);
        in.get(o.triangle_count);
    }
    Result<TupleSpace> tuples = TupleSpace::make(std::move(objects));
    if (!tuples)
        return invalid(tuples.error().message);
    header.tuples = std::move(*tuples);
    if (!in.get(parameters_size) || parameters_size > in.remaining())
        return invalid("truncated header (parameters)");
    header.parameters.resize(parameters_size);
    in.get_bytes(header.parameters.data(), parameters_size);
    if (!in.get(entry_count))
        return invalid("truncated header (entry count)");
    if (in.remaining() != 0)
        return invalid("header_size exceeds the header by " +
                       std::to_string(in.remaining()) + " bytes");
    return header;
}

} // namespace

std::vector<std::uint8_t> serialize(const Table& table) {
    const TableHeader& h = table.header();
    std::vector<std::uint8_t> header_bytes;
    Writer header(header_bytes);
    header.put(static_cast<std::uint32_t>(h.chain));
    header.put(h.light);
    header.put(h.receiver);
    header.put(h.res);
    header.put_bytes(h.key.data(), h.key.size());
    header.put(static_cast<std::uint32_t>(h.tuples.objects().size()));
    for (const TupleObject& o : h.tuples.objects()) {
        header.put(o.object);
        header.put(o.triangle_count);
    }
    CAUSTICS_CHECK(h.parameters.size() < (std::uint64_t{1} << 32));
    header.put(static_cast<std::uint32_t>(h.parameters.size()));
    header.put_bytes(h.parameters.data(), h.parameters.size());
    header.put(table.entry_count());

    std::vector<std::uint8_t> bytes;
    bytes.reserve(k_prefix_size + header_bytes.size() +
                  table.cell_offsets().size_bytes() + table.tuples().size_bytes() +
                  table.tuples2().size_bytes() + table.bounds().size_bytes() + 8);
    Writer out(bytes);
    out.put_bytes(k_magic, sizeof(k_magic));
    out.put(k_table_format_version);
    out.put(static_cast<std::uint32_t>(header_bytes.size()));
    out.put_bytes(header_bytes.data(), header_bytes.size());
    out.put_array(table.cell_offsets());
    out.put_array(table.tuples());
    out.put_array(table.tuples2());
    out.put_array(table.bounds());
    out.put(static_cast<std::uint64_t>(XXH3_64bits(bytes.data(), bytes.size())));
    return bytes;
}

Result<Table> deserialize(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < sizeof(k_magic))
        return invalid("truncated: " + std::to_string(bytes.size()) + " bytes, no magic");
    if (std::memcmp(bytes.data(), k_magic, sizeof(k_magic)) != 0)
        return invalid("bad magic: not a caustics table");
    Reader in(bytes.subspan(sizeof(k_magic)));
    std::uint32_t version = 0, header_size = 0;
    if (!in.get(version))
        return invalid("truncated: no format version");
    if (version > k_table_format_version)
        return invalid("table format version " + std::to_string(version) +
                       " is newer than this program's " +
                       std::to_string(k_table_format_version));
    if (version != k_table_format_version)
        return invalid("unknown table format version " + std::to_string(version));
    if (!in.get(header_size))
        return invalid("truncated: no header size");
    if (header_size > in.remaining())
        return invalid("truncated header");
    std::uint64_t n = 0;
    CAUSTICS_TRY_ASSIGN(TableHeader header,
                        parse_header(bytes.subspan(k_prefix_size, header_size), n));

    // Expected total size; n is capped first so that nothing below overflows.
    const bool two = is_two_bounce(header.chain);
    const std::uint64_t cells = std::uint64_t{header.res} * header.res;
    const std::uint64_t have = bytes.size();
    if (n > have / 8)
        return invalid("truncated: entry count " + std::to_string(n) +
                       " needs more bytes");
    const std::uint64_t expected =
        k_prefix_size + header_size + 8 * (cells + 1) + n * (two ? 12 : 8) + 8;
    if (have < expected)
        return invalid("truncated: " + std::to_string(have) + " bytes, expected " +
                       std::to_string(expected));
    if (have > expected)
        return invalid(std::to_string(have - expected) + " trailing bytes");
    std::uint64_t stored = 0;
    Reader tail(bytes.subspan(bytes.size() - 8));
    tail.get(stored);
    if (stored != XXH3_64bits(bytes.data(), bytes.size() - 8))
        return invalid("checksum mismatch: the table is corrupt");

    Reader arrays(bytes.subspan(k_prefix_size + header_size));
    auto offsets = arrays.get_array<std::uint64_t>(cells + 1);
    auto tuples = arrays.get_array<std::uint32_t>(n);
    auto tuples2 = arrays.get_array<std::uint32_t>(two ? n : 0);
    auto bounds = arrays.get_array<float>(n);
    return Table::make(std::move(header), std::move(offsets), std::move(tuples),
                       std::move(tuples2), std::move(bounds));
}

} // namespace caustics::table
