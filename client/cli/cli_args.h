// SPDX-License-Identifier: Apache-2.0
// ArgReader: the flag loop shared by the caustics-* command lines (caustics-bounds,
// caustics-render, caustics-cache). It walks argv once, reads and checks flag values, and
// reports every usage error the same way (STYLE.md, CLI):
//   stderr: "TOOL: MESSAGE\n(see TOOL --help)\n", exit status 2.
// Usage:
//   ArgReader args("caustics-x", k_usage, CAUSTICS_VERSION, argc, argv);
//   while (args.next()) {
//       args.answer_help_or_version();
//       if (args.arg() == "--threads") threads = args.integer(1, 4096);
//       else args.take_scene(scene_path);
//   }
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

namespace caustics::cli {

// The sign a number read by ArgReader::number must have.
enum class NumberSign { any, non_negative, positive };

class ArgReader {
  public:
    // Reads argv[1..argc) of `tool`, the name that starts every message and the --version
    // line; `usage` is the --help text and `version` the version number. Keeps pointers:
    // all three strings and argv must outlive the reader.
    ArgReader(const char* tool, const char* usage, const char* version, int argc,
              char** argv);

    // Moves to the next argument; returns false when none is left.
    bool next();
    // Returns the current argument (the flag, for the value readers below).
    std::string_view arg() const { return m_arg; }

    // On -h/--help prints the usage to stdout, on --version prints "TOOL VERSION", and
    // exits 0 either way; returns for any other argument.
    void answer_help_or_version() const;

    // Returns the argument after the current flag and steps over it; usage error
    // "FLAG needs a value" when there is none.
    const char* value();
    // Returns value() as a decimal integer in [lo, hi]; usage error
    // "FLAG expects an integer in [LO, HI], got 'TEXT'" otherwise.
    long long integer(long long lo, long long hi);
    // Returns value() when it is HOST:PORT (common/util/host_port.h: port 1..65535, IPv6
    // in brackets); usage error "FLAG: 'TEXT' is not HOST:PORT: WHY" otherwise.
    std::string host_port();
    // Returns value() as a decimal integer in [0, 2^64 - 1]; usage error
    // "FLAG expects an integer in [0, 18446744073709551615], got 'TEXT'" otherwise.
    // Every message quotes TEXT as typed (escaped, cut: common/util/excerpt.h), with
    // " (negative)" after a negative number where the range has none.
    std::uint64_t unsigned_integer();
    // Returns value() as a finite number of the given sign; usage error "FLAG expects a
    // number", "... a non-negative number" or "... a positive number", ", got 'TEXT'".
    double number(NumberSign sign);
    // Returns the index of value() in `choices` (two or more); usage error
    // "FLAG expects A, B or C, got 'TEXT'" when it is none of them.
    std::size_t choice(std::initializer_list<std::string_view> choices);

    // For an argument no flag claimed: usage error "unknown option 'ARG'" when it starts
    // with '-'; returns otherwise (a positional argument).
    void reject_unknown_option() const;
    // Takes the current (positional) argument as the scene path; usage errors for an
    // unknown option and for a second scene ("more than one scene given ('A' and 'B')").
    void take_scene(std::string& scene_path) const;

    // Prints "TOOL: MESSAGE" and "(see TOOL --help)" to stderr and exits 2.
    [[noreturn]] void usage_error(const std::string& message) const;

  private:
    const char* m_tool;
    const char* m_usage;
    const char* m_version;
    int m_argc;
    char** m_argv;
    int m_index = 0;  // of the current argument; 0 before the first next()
    std::string_view m_arg;
};

}  // namespace caustics::cli
