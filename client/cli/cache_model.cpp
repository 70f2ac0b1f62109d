// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cache_model.h"

namespace caustics::cli {

std::string_view verify_status_name(VerifyStatus status) {
    switch (status) {
    case VerifyStatus::ok: return "ok";
    case VerifyStatus::missing: return "missing";
    case VerifyStatus::size_mismatch: return "size_mismatch";
    case VerifyStatus::checksum_mismatch: return "checksum_mismatch";
    case VerifyStatus::format_newer: return "format_newer";
    case VerifyStatus::undecodable: return "undecodable";
    case VerifyStatus::header_mismatch: return "header_mismatch";
    }
    return "unknown";
}

}  // namespace caustics::cli
