// SPDX-License-Identifier: Apache-2.0
// The one HOST:PORT grammar of the command lines (issue 14.8): caustics-server --listen
// and the clients' --server. HOST is a DNS name (letters, digits, '-', '.'), an IPv4
// literal or an IPv6 literal in brackets ("[::1]:50051"); PORT is decimal, no sign.
#pragma once

#include <string>
#include <string_view>

#include "common/util/result.h"

namespace caustics {

struct HostPort {
    std::string host;  // without the brackets of an IPv6 literal
    int port = 0;
    bool ipv6 = false;  // host is an IPv6 literal

    // Returns "host:port", or "[host]:port" for IPv6.
    std::string to_string() const;
};

// Parses `text` as HOST:PORT with PORT in [min_port, 65535] (1 for a server to reach; a
// listener may pass 0 for "any free port"). Fails invalid_argument naming what is wrong
// ("missing the :PORT", "port 99999 is not in [1, 65535]", "'x y' is not a host name").
Result<HostPort> parse_host_port(std::string_view text, int min_port = 1);

}  // namespace caustics
