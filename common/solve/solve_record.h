// SPDX-License-Identifier: Apache-2.0
// Recorded exact-solver calls (issue 10): the inputs of solve_paths_with_stats as a
// renderer made them, written by `caustics-render --record-solves FILE` and replayed by
// `caustics-solve-bench FILE`, so solver changes are timed and compared on real lookups.
//
// File format (little-endian, as the x86-64 / AArch64 hosts we build for):
//   8 bytes  magic "CSOLVE1\n"
//   u64      lookups   cell lookups of the render the records come from
//   u64      count     number of records
//   count x  record    29 doubles: p0, e1, e2, n0, dn1, dn2 (the triangle, 18), light (3),
//                      x2 (3), receiver normal (3), ior, event (0 reflection, 1 refraction)
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/solve/specular_solve.h"
#include "common/util/result.h"

namespace caustics::solve {

// One call solve_paths_with_stats(tri, light, x2, event, ior, {receiver_normal}).
struct SolveRecord {
    bounds::SpecularTriangle tri;
    Vec3 light{0.0}, x2{0.0}, receiver_normal{0.0};
    Event event = Event::reflection;
    double ior = 1.0;
};

struct SolveRecordFile {
    std::uint64_t lookups = 0;  // cell lookups made while these solves were recorded
    std::vector<SolveRecord> records;
};

// Doubles per record: triangle 18, light 3, x2 3, receiver normal 3, ior 1, event 1.
inline constexpr std::size_t k_record_doubles = 29;

// Writes `file` to `path` (replacing it). io_error on failure.
Result<void> write_solve_records(const std::filesystem::path& path,
                                 const SolveRecordFile& file);

// Reads a file written by write_solve_records. invalid_argument for a foreign or
// truncated file or an event that is neither 0 nor 1; not_found / io_error otherwise.
Result<SolveRecordFile> read_solve_records(const std::filesystem::path& path);

}  // namespace caustics::solve
