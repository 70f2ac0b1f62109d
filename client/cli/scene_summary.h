// SPDX-License-Identifier: Apache-2.0
// Human-readable summary of a loaded scene: objects, mesh hashes, receivers, chains.
#pragma once

#include <string>

#include "common/scene/scene.h"

namespace caustics::cli {

// Returns a multi-line report of the validated scene for `--analyze`.
std::string summarize_scene(const scene::Scene& scene);

}  // namespace caustics::cli
