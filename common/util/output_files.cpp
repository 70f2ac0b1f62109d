// SPDX-License-Identifier: Apache-2.0
#include "common/util/output_files.h"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace caustics {
namespace {

namespace fs = std::filesystem;

// What identifies a file: device and inode when it exists, else its canonical path.
struct Identity {
    bool exists = false;
    dev_t device = 0;
    ino_t inode = 0;
    fs::path canonical;
};

Identity identify(const fs::path& path) {
    Identity id;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
        id.exists = true;
        id.device = st.st_dev;
        id.inode = st.st_ino;
        return id;
    }
    // Absolute first: weakly_canonical leaves a relative path with no existing prefix
    // ("out.exr") relative, but resolves "./out.exr".
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec).lexically_normal();
    id.canonical = fs::weakly_canonical(absolute, ec);
    if (ec)
        id.canonical = absolute;
    return id;
}

// An existing file is never the same as one that does not exist yet.
bool same_file(const Identity& a, const Identity& b) {
    if (a.exists != b.exists)
        return false;
    if (a.exists)
        return a.device == b.device && a.inode == b.inode;
    return a.canonical == b.canonical;
}

const char* kind_of(fs::file_type type) {
    switch (type) {
    case fs::file_type::regular: return "a file";
    case fs::file_type::directory: return "a folder";
    case fs::file_type::block:
    case fs::file_type::character: return "a device";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
    }
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

std::uint64_t next_serial() {
    static std::atomic<std::uint64_t> counter{0};
    return counter++;
}

void remove_quietly(const fs::path& path) {
    std::error_code ec;
    fs::remove(path, ec);
}

}  // namespace

Result<void> check_distinct_outputs(const std::vector<NamedPath>& inputs,
                                    const std::vector<NamedPath>& outputs) {
    std::vector<Identity> input_ids, output_ids;
    for (const NamedPath& in : inputs)
        input_ids.push_back(identify(in.path));
    for (std::size_t o = 0; o < outputs.size(); ++o) {
        const Identity id = identify(outputs[o].path);
        const auto clash = [&](const NamedPath& other) {
            return fail(ErrorCode::invalid_argument,
                        outputs[o].name + " " + outputs[o].path.string() +
                            " is the same file as " + other.name + " " +
                            other.path.string() + " (an output must not overwrite an " +
                            "input or another output)");
        };
        for (std::size_t i = 0; i < inputs.size(); ++i)
            if (same_file(id, input_ids[i]))
                return clash(inputs[i]);
        for (std::size_t e = 0; e < o; ++e)
            if (same_file(id, output_ids[e]))
                return clash(outputs[e]);
        output_ids.push_back(id);
    }
    return {};
}

Result<void> check_writable_output(const NamedPath& output) {
    const std::string where = output.name + " " + output.path.string() + ": ";
    std::error_code ec;
    const fs::file_status status = fs::status(output.path, ec);
    // Absent, or its folder is not one (said below): anything else (a symlink loop,
    // permissions) is reported as it is.
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
        return fail(ErrorCode::io_error, where + ec.message());
    if (fs::exists(status) && !fs::is_regular_file(status))
        return fail(ErrorCode::io_error, where + "it exists and is " +
                                             kind_of(status.type()) +
                                             " (only a regular file is replaced)");
    fs::path folder = output.path.parent_path();
    if (folder.empty())
        folder = ".";
    const fs::file_status folder_status = fs::status(folder, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
        return fail(ErrorCode::io_error, where + "folder " + folder.string() + ": " +
                                             ec.message());
    if (!fs::exists(folder_status))
        return fail(ErrorCode::io_error,
                    where + "folder " + folder.string() + " does not exist");
    if (!fs::is_directory(folder_status))
        return fail(ErrorCode::io_error, where + folder.string() + " is not a folder (it is " +
                                             kind_of(folder_status.type()) + ")");
    const fs::path probe = folder / (".caustics-write-probe-" + std::to_string(::getpid()) +
                                     "-" + std::to_string(next_serial()));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0)
        return fail(ErrorCode::io_error, where + "folder " + folder.string() +
                                             " is not writable: " + std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
    return {};
}

Result<void> replace_file(const fs::path& tmp, const fs::path& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (fs::exists(status) && !fs::is_regular_file(status)) {
        remove_quietly(tmp);
        return fail(ErrorCode::io_error, "cannot write " + quoted(path) + ": it is " +
                                             kind_of(status.type()) +
                                             " (only a regular file is replaced)");
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int error = errno;
        remove_quietly(tmp);
        return fail(ErrorCode::io_error, "cannot write " + quoted(path) +
                                             ": rename failed: " + std::strerror(error));
    }
    return {};
}

fs::path temp_path_next_to(const fs::path& path) {
    fs::path tmp = path;
    tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(next_serial());
    return tmp;
}

StagedFiles::~StagedFiles() {
    for (const Entry& e : m_entries)
        remove_quietly(e.tmp);
}

void StagedFiles::add(fs::path tmp, fs::path path) {
    m_entries.push_back(Entry{std::move(tmp), std::move(path)});
}

Result<void> StagedFiles::commit() {
    for (std::size_t k = 0; k < m_entries.size(); ++k) {
        if (auto done = replace_file(m_entries[k].tmp, m_entries[k].path); !done) {
            for (std::size_t d = 0; d < k; ++d)  // no partial set of outputs
                remove_quietly(m_entries[d].path);
            return done;  // the destructor removes the temporaries not yet renamed
        }
    }
    m_entries.clear();
    return {};
}

}  // namespace caustics
