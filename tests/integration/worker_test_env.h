// SPDX-License-Identifier: Apache-2.0
// Shared pieces of the worker integration tests: temp dirs, the test scenes (shared
// meshes), and loopback ports that refuse or never answer connections.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "common/scene/scene.h"

namespace caustics::testing {

// A fresh directory under $TMPDIR (or /tmp), removed with its contents at destruction.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }

  private:
    std::filesystem::path m_path;
};

// Returns the scene parsed from `text` with meshes from the shared test meshes;
// ADD_FAILUREs (and returns an empty scene) when it does not parse.
scene::Scene load_scene_text(const std::string& text);

// A 12 x 12 wall receiver at z = 3 lit through plane_low.obj mirrors (chain R only):
// object 0 the mirror as stored, with mirrors = 2 also object 1, the same mesh scaled
// 0.5 and moved (another content hash); one or two point lights. Cheap bounding
// parameters (min_box 1e-2) at grid resolution `res`. The R table of light 0 has the
// same key in every scene with the same mirror count and resolution.
std::string mirror_scene(int res, int mirrors, int lights);

// The mirror (object 0) and ball80.obj scaled 0.3 as glass (object 1): chains R and T,
// res 32 and coarse parameters (refraction bounding costs ~3 ms per node).
std::string mirror_and_glass_scene();

// Replaces the first `from` in `text` by `to`; ADD_FAILUREs when `from` is absent.
void replace_first(std::string& text, std::string_view from, std::string_view to);

// Returns a 127.0.0.1 port that nothing listens on (bound, then closed).
int closed_port();

// A 127.0.0.1 socket that completes TCP handshakes (listen backlog) but never reads or
// writes: a hung server.
class SilentListener {
  public:
    SilentListener();
    ~SilentListener();
    SilentListener(const SilentListener&) = delete;
    SilentListener& operator=(const SilentListener&) = delete;
    int port() const { return m_port; }

  private:
    int m_fd = -1;
    int m_port = 0;
};

}  // namespace caustics::testing
