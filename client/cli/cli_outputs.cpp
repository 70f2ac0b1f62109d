// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cli_outputs.h"

#include <cstdio>
#include <cstdlib>

namespace caustics::cli {

void usage_exit(const char* tool, const std::string& message) {
    std::fprintf(stderr, "%s: %s\n(see %s --help)\n", tool, message.c_str(), tool);
    std::exit(2);
}

Result<void> check_outputs(const char* tool, const std::vector<NamedPath>& inputs,
                           const std::vector<NamedPath>& outputs) {
    if (auto distinct = check_distinct_outputs(inputs, outputs); !distinct)
        usage_exit(tool, distinct.error().message);
    for (const NamedPath& output : outputs)
        CAUSTICS_TRY(check_writable_output(output));
    return {};
}

}  // namespace caustics::cli
