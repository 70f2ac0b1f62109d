// SPDX-License-Identifier: Apache-2.0
// The output checks every caustics-* tool runs before any work (issue 14, defects 5
// and 6), over common/util/output_files.h:
//   1. no output is the same file as an input or another output: a usage error
//      ("TOOL: --csv P is the same file as --db Q", exit 2);
//   2. every output can be written (its folder exists, is writable; an existing output is
//      a regular file): returned as an error for the tool to report (exit 1).
#pragma once

#include <vector>

#include "common/util/output_files.h"
#include "common/util/result.h"

namespace caustics::cli {

// Prints "TOOL: MESSAGE" and "(see TOOL --help)" to stderr and exits 2 (the usage-error
// format of ArgReader, cli_args.h).
[[noreturn]] void usage_exit(const char* tool, const std::string& message);

// Runs check 1 (exits 2 on a clash) and then check 2 on every output.
Result<void> check_outputs(const char* tool, const std::vector<NamedPath>& inputs,
                           const std::vector<NamedPath>& outputs);

}  // namespace caustics::cli
