// SPDX-License-Identifier: Apache-2.0
// parse_host_port: the one HOST:PORT grammar of --listen and --server (issue 14.8).
#include "common/util/host_port.h"

#include <gtest/gtest.h>

namespace caustics {
namespace {

TEST(HostPort, AcceptsNamesIpv4AndBracketedIpv6) {
    auto a = parse_host_port("127.0.0.1:50051");
    ASSERT_TRUE(a.has_value()) << a.error().message;
    EXPECT_EQ(a->host, "127.0.0.1");
    EXPECT_EQ(a->port, 50051);
    EXPECT_FALSE(a->ipv6);
    auto b = parse_host_port("cache-1.example.org:1");
    ASSERT_TRUE(b.has_value()) << b.error().message;
    EXPECT_EQ(b->host, "cache-1.example.org");
    EXPECT_EQ(b->port, 1);
    auto c = parse_host_port("[::1]:65535");
    ASSERT_TRUE(c.has_value()) << c.error().message;
    EXPECT_EQ(c->host, "::1");
    EXPECT_EQ(c->port, 65535);
    EXPECT_TRUE(c->ipv6);
    EXPECT_EQ(c->to_string(), "[::1]:65535");
    EXPECT_EQ(a->to_string(), "127.0.0.1:50051");
}

TEST(HostPort, PortZeroOnlyWhenTheCallerAllowsIt) {
    EXPECT_FALSE(parse_host_port("127.0.0.1:0").has_value());  // a client needs a port
    auto any = parse_host_port("127.0.0.1:0", 0);              // a listener: any free one
    ASSERT_TRUE(any.has_value());
    EXPECT_EQ(any->port, 0);
}

// Returns the error message of parsing `text` (empty when it parses).
std::string why(const char* text, int min_port = 1) {
    auto parsed = parse_host_port(text, min_port);
    return parsed ? std::string() : parsed.error().message;
}

TEST(HostPort, RefusesMalformedAddressesSayingWhy) {
    EXPECT_NE(why("127.0.0.1:99999").find("port 99999 is not in [1, 65535]"),
              std::string::npos);
    EXPECT_NE(why("127.0.0.1:65536", 0).find("is not in [0, 65535]"), std::string::npos);
    EXPECT_NE(why("127.0.0.1").find("missing the :PORT"), std::string::npos);
    EXPECT_NE(why("127.0.0.1:").find("missing the :PORT"), std::string::npos);
    EXPECT_NE(why("bogus").find("'bogus' is not HOST:PORT"), std::string::npos);
    EXPECT_NE(why(":50051").find("missing the HOST"), std::string::npos);
    EXPECT_NE(why("::1:50051").find("in brackets"), std::string::npos);
    EXPECT_NE(why("[::1:50051").find("closing ']'"), std::string::npos);
    EXPECT_NE(why("[zz::1]:1").find("not an IPv6 address"), std::string::npos);
    EXPECT_NE(why("[::1]50051").find("missing the :PORT"), std::string::npos);
    EXPECT_NE(why("a b:1").find("'a b' is not a host name"), std::string::npos);
    EXPECT_NE(why("999.1.1.1:1").find("not a host name"), std::string::npos);
    EXPECT_NE(why("host:+80").find("is not a number"), std::string::npos);
    EXPECT_NE(why("host:-1").find("is not a number"), std::string::npos);
    EXPECT_NE(why("host:0x50").find("is not a number"), std::string::npos);
    EXPECT_NE(why("host:0000080").find("is not a number"), std::string::npos);
    EXPECT_NE(why("a..b:1").find("not a host name"), std::string::npos);
}

}  // namespace
}  // namespace caustics
