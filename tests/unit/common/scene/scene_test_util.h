// SPDX-License-Identifier: Apache-2.0
// Test helpers for the scene tests: a self-deleting temp directory and file writing.
#pragma once

#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <string_view>

#include <unistd.h>

namespace caustics::scene::testing {

// A fresh directory under the system temp dir, removed with its contents on destruction.
class TempDir {
public:
    TempDir() {
        static std::atomic<int> counter{0};
        m_path = std::filesystem::temp_directory_path() /
                 ("caustics_scene_test_" + std::to_string(::getpid()) + "_" +
                  std::to_string(counter++));
        std::filesystem::remove_all(m_path);
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    TempDir(const TempDir &) = delete;
    TempDir& operator=(const TempDir &) = delete;

    const std::filesystem::path& path() const { return m_path; }

    // Writes `text` to path()/name (creating folders) and returns the full path.
    std::filesystem::path write(const std::string& name, std::string_view text) const {
        const std::filesystem::path p = m_path / name;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream out(p, std::ios::binary);
        out << text;
        return p;
    }

private:
    std::filesystem::path m_path;
};

inline const std::filesystem::path k_test_meshes = CAUSTICS_TEST_MESHES;

// A unit square in z = 0 as two triangles with +z normals.
inline constexpr std::string_view k_square_obj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n";

}  // namespace caustics::scene::testing
