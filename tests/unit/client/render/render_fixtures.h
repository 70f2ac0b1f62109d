// SPDX-License-Identifier: Apache-2.0
// Test scenes for the integrator and estimator tests: a scene JSON (meshes written to a
// temporary directory as OBJ), its Embree scene and its tables from compute_tables.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "client/render/embree_scene.h"
#include "common/bounds/table_compute.h"
#include "common/geometry/mesh.h"
#include "common/scene/scene.h"

namespace caustics::render::testing {

// A temporary directory removed on destruction.
class TempDir {
public:
    TempDir() {
        static int counter = 0;
        m_path = std::filesystem::temp_directory_path() /
                 ("caustics_render_test_" + std::to_string(::getpid()) + "_" +
                  std::to_string(counter++));
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    const std::filesystem::path& path() const { return m_path; }

private:
    std::filesystem::path m_path;
};

// Writes `mesh` as an OBJ (one v / vn per corner, faces in triangle order, so triangle
// ids are kept) to dir / name.
inline void write_obj(const geometry::Mesh& mesh, const std::filesystem::path& dir,
                      const std::string& name) {
    std::ofstream out(dir / name);
    char line[160];
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c) {
            const Vec3 p = mesh.position(t, c), n = mesh.normal(t, c);
            std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\nvn %.17g %.17g %.17g\n",
                          p.x, p.y, p.z, n.x, n.y, n.z);
            out << line;
        }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::size_t b = 3 * t + 1;
        out << "f " << b << "//" << b << " " << b + 1 << "//" << b + 1 << " " << b + 2
            << "//" << b + 2 << "\n";
    }
}

// A parsed scene with its Embree scene and tables (stable addresses: keep the pointer).
struct TestScene {
    scene::Scene scene;
    std::unique_ptr<EmbreeScene> embree;
    std::vector<table::Table> tables;
};

// Parses `json` (meshes relative to base_dir), builds Embree and, when `with_tables`,
// computes every table on 2 threads. Returns nullptr after ADD_FAILURE on any error.
inline std::unique_ptr<TestScene> build_scene(const std::string& json,
                                              const std::filesystem::path& base_dir,
                                              bool with_tables = true) {
    auto out = std::make_unique<TestScene>();
    auto sc = scene::parse_scene(json, base_dir, "render_test.json");
    if (!sc) {
        ADD_FAILURE() << sc.error().message;
        return nullptr;
    }
    out->scene = std::move(*sc);
    auto em = EmbreeScene::build(out->scene, "threads=1");
    if (!em) {
        ADD_FAILURE() << em.error().message;
        return nullptr;
    }
    out->embree = std::make_unique<EmbreeScene>(std::move(*em));
    if (with_tables) {
        bounds::ComputeOptions opt;
        opt.threads = 2;
        opt.progress = false;
        auto tables = bounds::compute_tables(out->scene, opt);
        if (!tables) {
            ADD_FAILURE() << tables.error().message;
            return nullptr;
        }
        out->tables = std::move(tables->tables);
    }
    return out;
}

}  // namespace caustics::render::testing
