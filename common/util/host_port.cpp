// SPDX-License-Identifier: Apache-2.0
#include "common/util/host_port.h"

#include <arpa/inet.h>

namespace caustics {
namespace {

tl::unexpected<Error> bad(std::string_view text, const std::string& why) {
    return fail(ErrorCode::invalid_argument,
                "'" + std::string(text) + "' is not HOST:PORT: " + why);
}

// A DNS name or an IPv4 literal: labels of letters, digits and '-', joined by dots.
bool is_host_name(std::string_view host) {
    if (host.empty() || host.size() > 253 || host.front() == '.' || host.front() == '-')
        return false;
    bool digits_and_dots = true;
    for (char c : host) {
        const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                           (c >= '0' && c <= '9');
        if (!alnum && c != '-' && c != '.')
            return false;
        if (!(c >= '0' && c <= '9') && c != '.')
            digits_and_dots = false;
    }
    if (host.find("..") != std::string_view::npos)
        return false;
    if (digits_and_dots) {  // numbers only: must be a valid dotted quad
        in_addr addr{};
        return inet_pton(AF_INET, std::string(host).c_str(), &addr) == 1;
    }
    return true;
}

}  // namespace

std::string HostPort::to_string() const {
    return (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Result<HostPort> parse_host_port(std::string_view text, int min_port) {
    HostPort out;
    std::string_view rest;
    if (text.starts_with("[")) {
        const auto close = text.find(']');
        if (close == std::string_view::npos)
            return bad(text, "an IPv6 address needs its closing ']'");
        out.host = std::string(text.substr(1, close - 1));
        in6_addr addr{};
        if (inet_pton(AF_INET6, out.host.c_str(), &addr) != 1)
            return bad(text, "'" + out.host + "' is not an IPv6 address");
        out.ipv6 = true;
        rest = text.substr(close + 1);
    } else {
        const auto colon = text.rfind(':');
        if (colon == std::string_view::npos)
            return bad(text, "missing the :PORT");
        out.host = std::string(text.substr(0, colon));
        if (out.host.find(':') != std::string::npos)
            return bad(text, "an IPv6 address goes in brackets, e.g. [::1]:50051");
        if (!is_host_name(out.host))
            return bad(text, out.host.empty() ? std::string("missing the HOST")
                                              : "'" + out.host + "' is not a host name");
        rest = text.substr(colon);
    }
    if (!rest.starts_with(":") || rest.size() < 2)
        return bad(text, "missing the :PORT");
    const std::string_view digits = rest.substr(1);
    long port = 0;
    for (char c : digits) {
        if (c < '0' || c > '9' || digits.size() > 5)
            return bad(text, "port '" + std::string(digits) + "' is not a number in [" +
                                 std::to_string(min_port) + ", 65535]");
        port = port * 10 + (c - '0');
    }
    if (port < min_port || port > 65535)
        return bad(text, "port " + std::string(digits) + " is not in [" +
                             std::to_string(min_port) + ", 65535]");
    out.port = static_cast<int>(port);
    return out;
}

}  // namespace caustics
