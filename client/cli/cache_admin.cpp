// SPDX-License-Identifier: Apache-2.0
// caustics-cache maintenance commands: verify, evict, export.
#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

#include "client/cli/cache_commands.h"
#include "client/cli/cache_format.h"
#include "client/cli/cache_json.h"
#include "common/table/table_csv.h"
#include "common/util/output_files.h"

namespace caustics::cli {
namespace {

std::string plural(std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string describe_row(const store::TableRecord& t, std::int64_t now) {
    return std::string(scene::chain_name(t.chain)) + ", light " + std::to_string(t.light) +
           ", receiver " + std::to_string(t.receiver) + ", " + std::to_string(t.entries) +
           " entries, " + format_bytes(t.payload_bytes) + ", last access " +
           format_age(now - t.last_access) + " ago";
}

// Writes `table` as CSV to a temporary file next to `path`, then renames it into place.
Result<void> write_csv_file(const std::string& path, const table::Table& table) {
    const std::string temporary = temp_path_next_to(path).string();
    {
        std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
        if (!file)
            return fail(ErrorCode::io_error, temporary + ": cannot open for writing");
        auto written = table::write_csv(table, file, true);
        file.flush();
        if (!written || !file) {
            std::error_code ignored;
            std::filesystem::remove(temporary, ignored);
            return fail(ErrorCode::io_error, temporary + ": write failed");
        }
    }
    return replace_file(temporary, path);
}

}  // namespace

int run_verify(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
               std::ostream& err) {
    std::vector<table::TableKey> keys;
    if (!command.args.empty()) {
        auto key = resolve_key(backend, command.args[0]);
        if (!key)
            return report_error(err, key.error());
        keys.push_back(*key);
    } else {
        auto rows = backend.list_tables();
        if (!rows)
            return report_error(err, rows.error());
        for (const auto& row : *rows)
            keys.push_back(row.key);
    }
    std::size_t bad = 0;
    Json results = Json::array();
    for (const auto& key : keys) {
        auto result = backend.verify(key);
        if (!result)
            return report_error(err, result.error());
        const bool ok = result->status == store::VerifyStatus::ok;
        bad += ok ? 0 : 1;
        if (command.json) {
            results.push_back(verify_json(*result));
        } else if (ok) {
            out << "ok    " << store::key_to_hex(key) << '\n';
        } else {
            out << "BAD   " << store::key_to_hex(key) << "  "
                << store::verify_status_name(result->status) << ": " << result->message
                << '\n';
        }
    }
    if (command.json) {
        Json j;
        j["results"] = std::move(results);
        j["ok"] = keys.size() - bad;
        j["bad"] = bad;
        out << j.dump(2) << '\n';
    } else {
        out << plural(keys.size(), "table", "tables") << " verified: " << keys.size() - bad
            << " ok, " << bad << " bad\n";
    }
    return bad == 0 ? 0 : 1;
}

int run_evict(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
              std::ostream& err) {
    const std::int64_t now = unix_now();
    const char* verb = command.dry_run ? "would evict" : "evicted";
    if (!command.older_than) {
        auto found = find_keyed_row(backend, command.args.at(0));
        if (!found)
            return report_error(err, found.error());
        auto removed = backend.evict(found->key, command.dry_run);
        if (!removed)
            return report_error(err, removed.error());
        if (!*removed || !found->row)
            return report_error(err, no_table_error(found->key));
        out << verb << " table " << store::key_to_hex(found->key) << " ("
            << describe_row(*found->row, now) << ")\n";
        return 0;
    }
    auto evicted = backend.evict_older_than(*command.older_than, command.dry_run);
    if (!evicted)
        return report_error(err, evicted.error());
    if (command.json) {
        Json j;
        j["dry_run"] = command.dry_run;
        j["tables"] = Json::array();
        for (const auto& t : evicted->tables)
            j["tables"].push_back(table_json(t, now));
        j["meshes"] = Json::array();
        for (const auto& m : evicted->meshes)
            j["meshes"].push_back(mesh_json(m));
        j["bytes"] = evicted->bytes;
        out << j.dump(2) << '\n';
        return 0;
    }
    for (const auto& t : evicted->tables)
        out << verb << " table " << store::key_to_hex(t.key) << " (" << describe_row(t, now)
            << ")\n";
    for (const auto& m : evicted->meshes)
        out << verb << " mesh " << m.hash.to_hex() << " (" << m.triangles << " triangles, "
            << format_bytes(m.bytes) << ", no table uses it)\n";
    out << verb << " " << plural(evicted->tables.size(), "table", "tables") << " and "
        << plural(evicted->meshes.size(), "mesh", "meshes") << ", "
        << format_bytes(evicted->bytes) << '\n';
    return 0;
}

int run_export(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
               std::ostream& err) {
    auto key = resolve_key(backend, command.args.at(0));
    if (!key)
        return report_error(err, key.error());
    auto table = backend.fetch_table(*key);
    if (!table)
        return report_error(err, table.error());
    if (!*table)
        return report_error(err, Error{ErrorCode::not_found,
                                 "no usable table " + store::key_to_hex(*key) +
                                     " (absent, or it failed its checks: see verify)"});
    auto written = write_csv_file(*command.csv, **table);
    if (!written)
        return report_error(err, written.error());
    out << "wrote " << (*table)->entry_count() << " entries of table "
        << store::key_to_hex(*key) << " to " << *command.csv << '\n';
    return 0;
}

} // namespace caustics::cli
