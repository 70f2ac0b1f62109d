// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cli_args.h"

#include "client/cli/cli_outputs.h"
#include "common/util/excerpt.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/util/host_port.h"

namespace caustics::cli {

ArgReader::ArgReader(const char* tool, const char* usage, const char* version, int argc,
                     char** argv)
    : m_tool(tool), m_usage(usage), m_version(version), m_argc(argc), m_argv(argv) {}

bool ArgReader::next() {
    if (m_index + 1 >= m_argc)
        return false;
    m_arg = m_argv[++m_index];
    return true;
}

void ArgReader::answer_help_or_version() const {
    if (m_arg == "-h" || m_arg == "--help") {
        std::fputs(m_usage, stdout);
        std::exit(0);
    }
    if (m_arg == "--version") {
        std::printf("%s %s\n", m_tool, m_version);
        std::exit(0);
    }
}

const char* ArgReader::value() {
    if (m_index + 1 >= m_argc)
        usage_error(std::string(m_arg) + " needs a value");
    return m_argv[++m_index];
}

namespace {

// The value as typed, quoted and escaped (excerpt.h), and "(negative)" for a negative
// number where none is allowed: "got '-5' (negative)".
std::string got(const char* text, bool negative_allowed) {
    return "got '" + excerpt(text) + "'" +
           (!negative_allowed && text[0] == '-' ? " (negative)" : "");
}

}  // namespace

long long ArgReader::integer(long long lo, long long hi) {
    const char* text = value();
    char* end = nullptr;
    errno = 0;
    const long long parsed = std::strtoll(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || parsed < lo || parsed > hi)
        usage_error(std::string(m_arg) + " expects an integer in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "], " + got(text, lo < 0));
    return parsed;
}

std::string ArgReader::host_port() {
    const char* text = value();
    auto parsed = parse_host_port(text, 1);
    if (!parsed)
        usage_error(std::string(m_arg) + ": " + parsed.error().message);
    return text;
}

std::uint64_t ArgReader::unsigned_integer() {
    const char* text = value();
    char* end = nullptr;
    errno = 0;
    const unsigned long long parsed = std::strtoull(text, &end, 10);
    // strtoull accepts "-1" (as 2^64 - 1): a leading '-' is refused here.
    if (end == text || *end != '\0' || errno == ERANGE || text[0] == '-')
        usage_error(std::string(m_arg) + " expects an integer in [0, 18446744073709551615], " +
                    got(text, false));
    return parsed;
}

double ArgReader::number(NumberSign sign) {
    const char* text = value();
    char* end = nullptr;
    const double parsed = std::strtod(text, &end);
    const bool sign_ok = sign == NumberSign::any ||
                         (sign == NumberSign::non_negative && parsed >= 0.0) ||
                         (sign == NumberSign::positive && parsed > 0.0);
    if (end == text || *end != '\0' || !std::isfinite(parsed) || !sign_ok) {
        const char* kind = sign == NumberSign::any            ? "a number"
                           : sign == NumberSign::non_negative ? "a non-negative number"
                                                              : "a positive number";
        usage_error(std::string(m_arg) + " expects " + kind + ", " +
                    got(text, sign == NumberSign::any));
    }
    return parsed;
}

std::size_t ArgReader::choice(std::initializer_list<std::string_view> choices) {
    const std::string_view text = value();
    std::string names;  // "A, B or C"
    std::size_t index = 0;
    for (const std::string_view name : choices) {
        if (name == text)
            return index;
        if (index > 0)
            names += index + 1 == choices.size() ? " or " : ", ";
        names += name;
        ++index;
    }
    usage_error(std::string(m_arg) + " expects " + names + ", got '" + excerpt(text) + "'");
}

void ArgReader::reject_unknown_option() const {
    if (m_arg.starts_with("-"))
        usage_error("unknown option '" + excerpt(m_arg) + "'");
}

void ArgReader::take_scene(std::string& scene_path) const {
    reject_unknown_option();
    if (!scene_path.empty())
        usage_error("more than one scene given ('" + scene_path + "' and '" +
                    std::string(m_arg) + "')");
    scene_path = m_arg;
}

void ArgReader::usage_error(const std::string& message) const {
    usage_exit(m_tool, message);
}

}  // namespace caustics::cli
