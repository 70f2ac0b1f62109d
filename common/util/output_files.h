// SPDX-License-Identifier: Apache-2.0
// Output-file safety shared by the caustics-* tools (issue 14, defects 5 and 6):
//   - check_distinct_outputs: no output is the same file as an input or another output
//     (compared by device and inode; outputs that do not exist yet by canonical path);
//   - check_writable_output: before any work, the output's folder exists, is a folder and
//     is writable (a probe file is created and removed), and an existing output is a
//     regular file;
//   - replace_file: the final rename of a finished temporary file, which replaces only a
//     regular file (never a folder, device, FIFO or socket).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/util/result.h"

namespace caustics {

// A file a command reads or writes, with the name messages give it: the flag ("--out",
// "--cache-db") or the role ("the scene", "mesh of objects[2]").
struct NamedPath {
    std::string name;
    std::filesystem::path path;
};

// Fails (invalid_argument, a usage error for the tools) when an output is the same file
// as an input or as an earlier output: "--out P is the same file as --cache-db Q". Two
// existing files are the same when device and inode match; a path that does not exist
// yet is compared by its weakly canonical form (symlinks and ".." resolved).
Result<void> check_distinct_outputs(const std::vector<NamedPath>& inputs,
                                    const std::vector<NamedPath>& outputs);

// Fails (io_error) unless `output` can be written: "--out P: folder F does not exist" |
// "...: F is not a folder" | "...: folder F is not writable: <errno text>" | "...: P
// exists and is not a regular file (a folder)". The probe is a file
// ".caustics-write-probe-<pid>-<n>" created and removed in the folder.
Result<void> check_writable_output(const NamedPath& output);

// Renames the finished temporary file `tmp` over `path` when `path` is absent or a
// regular file (or a symlink to one: the link is replaced); removes `tmp` otherwise and
// on failure. Fails (io_error) "cannot write 'P': ..." with the errno text of the rename.
Result<void> replace_file(const std::filesystem::path& tmp,
                          const std::filesystem::path& path);

// Returns a temporary path next to `path`, unique in this process and across processes:
// path + ".tmp-<pid>-<n>".
std::filesystem::path temp_path_next_to(const std::filesystem::path& path);

// Finished temporary files that become their outputs together: commit() renames them
// all (in order); a StagedFiles destroyed before commit() removes every temporary, so a
// failed run leaves none of its outputs behind (README: nothing is left behind).
class StagedFiles {
  public:
    StagedFiles() = default;
    StagedFiles(const StagedFiles&) = delete;
    StagedFiles& operator=(const StagedFiles&) = delete;
    ~StagedFiles();

    // Records that `tmp` holds the finished contents of `path`.
    void add(std::filesystem::path tmp, std::filesystem::path path);
    // Renames every temporary over its output. If one rename fails, the outputs already
    // renamed are removed as well (no partial set) and the error is returned.
    Result<void> commit();

  private:
    struct Entry {
        std::filesystem::path tmp;
        std::filesystem::path path;
    };
    std::vector<Entry> m_entries;
};

}  // namespace caustics
