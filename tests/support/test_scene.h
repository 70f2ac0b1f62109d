// SPDX-License-Identifier: Apache-2.0
// Scenes for tests, parsed from JSON text with meshes from the vendored test meshes
// (tests/data/meshes, compiled in as CAUSTICS_TEST_MESHES). A scene that does not parse
// (a missing mesh included) throws, so GoogleTest fails the test with the parser's
// message instead of the test running on an empty scene.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "common/scene/scene.h"

namespace caustics::testing {

// Returns the scene parsed from `json` with mesh paths relative to `base_dir`; throws
// std::runtime_error naming `name` and the parse error when it does not parse.
inline scene::Scene parse_test_scene(const std::string& json, const std::string& name,
                                     const std::filesystem::path& base_dir =
                                         CAUSTICS_TEST_MESHES) {
    auto parsed = scene::parse_scene(json, base_dir, name);
    if (!parsed)
        throw std::runtime_error("test scene " + name + " does not parse: " +
                                 parsed.error().message);
    return std::move(*parsed);
}

}  // namespace caustics::testing
