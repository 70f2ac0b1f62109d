// SPDX-License-Identifier: Apache-2.0
// caustics-cache inspection commands: ls, show, stats (and key resolution).
#include "client/cli/cache_commands.h"

#include <cstdio>
#include <map>
#include <set>

#include "client/cli/cache_format.h"
#include "client/cli/cache_json.h"
#include "common/table/key_text.h"

namespace caustics::cli {
namespace {

std::string padded(std::string text, std::size_t width, bool right = true) {
    if (text.size() >= width)
        return text;
    const std::string pad(width - text.size(), ' ');
    return right ? pad + text : text + pad;
}

bool is_hex(std::string_view text) {
    for (char c : text)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F')))
            return false;
    return true;
}

std::string lower(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (c >= 'A' && c <= 'F')
            c = static_cast<char>(c - 'A' + 'a');
    return out;
}

void print_table_line(std::ostream& out, const TableRow& t, std::int64_t now) {
    out << "  " << table::key_to_hex(t.key) << "  " << padded(std::string(scene::chain_name(t.chain)), 5, false)
        << padded(std::to_string(t.light), 6) << padded(std::to_string(t.receiver), 9)
        << padded(std::to_string(t.res), 6) << padded(std::to_string(t.entries), 11)
        << padded(format_bytes(t.payload_bytes), 11)
        << padded(format_age(now - t.last_access), 6) << '\n';
}

}  // namespace

Result<table::TableKey> resolve_key(CacheBackend& backend, std::string_view text) {
    if (text.size() == 32) {
        if (auto key = table::key_from_hex(text))
            return *key;
    }
    if (text.size() < 4 || text.size() > 32 || !is_hex(text))
    {
        std::string message(1, '\'');  // appended, not "'" + ...: GCC 12 -Wrestrict noise
        message += text;
        message += "' is not a table key (32 hex digits, or a unique prefix of 4 or more)";
        return fail(ErrorCode::invalid_argument, std::move(message));
    }
    const std::string prefix = lower(text);
    CAUSTICS_TRY_ASSIGN(const auto rows, backend.list_tables());
    std::vector<table::TableKey> matches;
    for (const auto& row : rows)
        if (table::key_to_hex(row.key).starts_with(prefix))
            matches.push_back(row.key);
    if (matches.empty())
        return fail(ErrorCode::not_found, "no table with key " + prefix + "...");
    if (matches.size() > 1)
        return fail(ErrorCode::invalid_argument, "key prefix " + prefix + " is ambiguous (" +
                                                     std::to_string(matches.size()) +
                                                     " tables); give more digits");
    return matches.front();
}

Result<KeyedRow> find_keyed_row(CacheBackend& backend, std::string_view text) {
    KeyedRow out;
    CAUSTICS_TRY_ASSIGN(out.key, resolve_key(backend, text));
    CAUSTICS_TRY_ASSIGN(out.row, backend.find_table(out.key));
    return out;
}

Error no_table_error(const table::TableKey& key) {
    return Error{ErrorCode::not_found, "no table " + table::key_to_hex(key)};
}

int report_error(std::ostream& err, const Error& error) {
    err << "caustics-cache: error: " << error.message << '\n';
    return 1;
}

int run_ls(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
           std::ostream& err) {
    auto tables = backend.list_tables();
    if (!tables)
        return report_error(err, tables.error());
    auto meshes = backend.list_meshes();
    if (!meshes)
        return report_error(err, meshes.error());
    const std::int64_t now = unix_now();
    // Group by mesh hash: a table of several meshes (two-bounce) appears under each.
    std::map<scene::MeshHash, std::vector<const TableRow*>> by_mesh;
    std::vector<const TableRow*> unhashed;
    std::map<scene::MeshHash, const MeshRow*> stored;
    for (const auto& m : *meshes) {
        stored[m.hash] = &m;
        by_mesh[m.hash];
    }
    std::uint64_t entries = 0, bytes = 0;
    for (const auto& t : *tables) {
        entries += t.entries;
        bytes += t.payload_bytes;
        if (t.mesh_hashes.empty())
            unhashed.push_back(&t);
        for (const auto& hash : std::set<scene::MeshHash>(t.mesh_hashes.begin(),
                                                          t.mesh_hashes.end()))
            by_mesh[hash].push_back(&t);
    }
    if (command.json) {
        Json j;
        j["meshes"] = Json::array();
        for (const auto& [hash, list] : by_mesh) {
            const auto it = stored.find(hash);
            j["meshes"].push_back(
                listed_mesh_json(hash, it != stored.end() ? it->second : nullptr, list));
        }
        j["tables"] = Json::array();
        for (const auto& t : *tables)
            j["tables"].push_back(table_json(t, now));
        out << j.dump(2) << '\n';
        return 0;
    }
    auto header = [&] {
        out << "  " << padded("key", 32, false) << "  chain light receiver   res    entries"
            << "       size   age\n";
    };
    for (const auto& [hash, list] : by_mesh) {
        const auto it = stored.find(hash);
        out << "mesh " << hash.to_hex() << "  ";
        if (it != stored.end())
            out << it->second->triangles << " triangles, " << format_bytes(it->second->bytes)
                << ", stored " << format_age(now - it->second->created_at) << " ago";
        else
            out << "(mesh not stored)";
        out << ", " << list.size() << (list.size() == 1 ? " table\n" : " tables\n");
        if (!list.empty())
            header();
        for (const auto* t : list)
            print_table_line(out, *t, now);
    }
    if (!unhashed.empty()) {
        out << "tables without a mesh hash: " << unhashed.size() << '\n';
        header();
        for (const auto* t : unhashed)
            print_table_line(out, *t, now);
    }
    out << tables->size() << (tables->size() == 1 ? " table, " : " tables, ")
        << meshes->size() << (meshes->size() == 1 ? " mesh, " : " meshes, ") << entries
        << " entries, " << format_bytes(bytes) << " of tables (" << backend.describe()
        << ")\n";
    return 0;
}

int run_show(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
             std::ostream& err) {
    auto found = find_keyed_row(backend, command.args.at(0));
    if (!found)
        return report_error(err, found.error());
    if (!found->row)
        return report_error(err, no_table_error(found->key));
    const TableRow& t = *found->row;
    const std::int64_t now = unix_now();
    if (command.json) {
        out << table_json(t, now).dump(2) << '\n';
        return 0;
    }
    auto field = [&](const char* name, const std::string& value) {
        out << padded(name, 16, false) << value << '\n';
    };
    field("key", table::key_to_hex(t.key));
    field("chain", std::string(scene::chain_name(t.chain)));
    field("light", std::to_string(t.light));
    field("receiver", std::to_string(t.receiver));
    field("resolution", std::to_string(t.res) + " x " + std::to_string(t.res) + " cells");
    field("entries", std::to_string(t.entries));
    field("payload", format_bytes(t.payload_bytes) + " (" + std::to_string(t.payload_bytes) +
                         " bytes, format version " + std::to_string(t.format_version) + ")");
    field("checksum", "xxh3-64 " + checksum_hex(t.checksum));
    for (const auto& hash : t.mesh_hashes)
        field("mesh", hash.to_hex());
    field("producer", t.producer);
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.3f s", t.compute_seconds);
    field("compute time", seconds);
    field("created", format_time(t.created_at) + " (" + format_age(now - t.created_at) + " ago)");
    field("last access",
          format_time(t.last_access) + " (" + format_age(now - t.last_access) + " ago)");
    out << "parameters:\n";
    std::size_t start = 0;
    while (start < t.params.size()) {
        std::size_t end = t.params.find('\n', start);
        if (end == std::string::npos)
            end = t.params.size();
        out << "  " << t.params.substr(start, end - start) << '\n';
        start = end + 1;
    }
    return 0;
}

int run_stats(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
              std::ostream& err) {
    auto stats = backend.stats();
    if (!stats)
        return report_error(err, stats.error());
    const StoreTotals& s = stats->summary;
    if (command.json) {
        out << stats_json(*stats).dump(2) << '\n';
        return 0;
    }
    out << "Statistics (" << backend.describe() << "):\n";
    for (const CounterRow& c : stats->counters)
        out << "  " << padded(c.name, 22, false) << padded(std::to_string(c.value), 14) << "  "
            << c.description << '\n';
    out << "Store:\n";
    out << "  tables                " << s.tables << " (" << s.table_entries << " entries, "
        << format_bytes(s.table_bytes) << ")\n";
    out << "  meshes                " << s.meshes << " (" << format_bytes(s.mesh_bytes) << ")\n";
    out << "  unfinished jobs       " << s.jobs_unfinished << '\n';
    out << "  file                  " << format_bytes(s.file_bytes) << ", schema version "
        << s.schema_version << '\n';
    return 0;
}

} // namespace caustics::cli
