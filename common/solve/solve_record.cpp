// SPDX-License-Identifier: Apache-2.0
#include "common/solve/solve_record.h"

#include <array>
#include <cstring>
#include <fstream>
#include <system_error>

namespace caustics::solve {
namespace {

constexpr char k_magic[8] = {'C', 'S', 'O', 'L', 'V', 'E', '1', '\n'};
// Header: magic, lookups, count.
constexpr std::size_t k_header_bytes = 8 + 8 + 8;

using Flat = std::array<double, k_record_doubles>;

Flat flatten(const SolveRecord& r) {
    const Vec3 v[] = {r.tri.p0, r.tri.e1, r.tri.e2, r.tri.n0, r.tri.dn1, r.tri.dn2,
                      r.light,  r.x2,     r.receiver_normal};
    Flat f{};
    for (std::size_t k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)
            f[3 * k + static_cast<std::size_t>(c)] = v[k][c];
    f[27] = r.ior;
    f[28] = r.event == Event::reflection ? 0.0 : 1.0;
    return f;
}

Result<SolveRecord> unflatten(const Flat& f, std::uint64_t index) {
    if (f[28] != 0.0 && f[28] != 1.0)
        return fail(ErrorCode::invalid_argument,
                    "record " + std::to_string(index) + ": event is neither 0 nor 1");
    Vec3 v[9];
    for (std::size_t k = 0; k < 9; ++k)
        v[k] = Vec3(f[3 * k], f[3 * k + 1], f[3 * k + 2]);
    SolveRecord r;
    r.tri = {v[0], v[1], v[2], v[3], v[4], v[5]};
    r.light = v[6];
    r.x2 = v[7];
    r.receiver_normal = v[8];
    r.ior = f[27];
    r.event = f[28] == 0.0 ? Event::reflection : Event::refraction;
    return r;
}

}  // namespace

Result<void> write_solve_records(const std::filesystem::path& path,
                                 const SolveRecordFile& file) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out)
        return fail(ErrorCode::io_error, path.string() + ": cannot open for writing: " +
                                             std::generic_category().message(errno));
    const std::uint64_t header[2] = {file.lookups, file.records.size()};
    out.write(k_magic, sizeof k_magic);
    out.write(reinterpret_cast<const char*>(header), sizeof header);
    for (const SolveRecord& r : file.records) {
        const Flat f = flatten(r);
        out.write(reinterpret_cast<const char*>(f.data()), sizeof(double) * f.size());
    }
    out.close();
    if (!out)
        return fail(ErrorCode::io_error, path.string() + ": write failed");
    return {};
}

Result<SolveRecordFile> read_solve_records(const std::filesystem::path& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec)
        return fail(ec == std::errc::no_such_file_or_directory ? ErrorCode::not_found
                                                               : ErrorCode::io_error,
                    path.string() + ": " + ec.message());
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    std::uint64_t header[2] = {};
    in.read(magic, sizeof magic);
    in.read(reinterpret_cast<char*>(header), sizeof header);
    if (!in || std::memcmp(magic, k_magic, sizeof magic) != 0)
        return fail(ErrorCode::invalid_argument,
                    path.string() + ": not a solve record file (caustics-render "
                                    "--record-solves writes them)");
    const std::uint64_t record_bytes = sizeof(double) * k_record_doubles;
    if ((size - k_header_bytes) / record_bytes < header[1] ||
        size != k_header_bytes + header[1] * record_bytes)
        return fail(ErrorCode::invalid_argument,
                    path.string() + ": truncated or oversized: header says " +
                        std::to_string(header[1]) + " records, the file holds " +
                        std::to_string((size - k_header_bytes) / record_bytes));
    SolveRecordFile file;
    file.lookups = header[0];
    file.records.reserve(header[1]);
    for (std::uint64_t i = 0; i < header[1]; ++i) {
        Flat f{};
        in.read(reinterpret_cast<char*>(f.data()), static_cast<std::streamsize>(record_bytes));
        if (!in)
            return fail(ErrorCode::io_error, path.string() + ": read failed");
        CAUSTICS_TRY_ASSIGN(SolveRecord r, unflatten(f, i));
        file.records.push_back(r);
    }
    return file;
}

}  // namespace caustics::solve
