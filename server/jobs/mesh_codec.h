// SPDX-License-Identifier: Apache-2.0
// Decoding of canonical mesh bytes (common/scene/mesh_hash.h grammar) back into a mesh,
// for meshes that reach the server by content hash.
#pragma once

#include <cstdint>
#include <span>

#include "common/geometry/mesh.h"
#include "common/util/result.h"

namespace caustics::jobs {

// Returns the mesh whose canonical bytes are `bytes`: one unshared position triple and
// one normal triple per triangle, in id order, degenerate flags recomputed from the
// positions (as geometry::update_degenerate_flags does for loaded meshes). Normals are
// kept bit for bit (no renormalization), so scene::canonical_mesh_bytes of the result
// equals `bytes` and the bounder sees the worker's numbers. Fails invalid_argument when
// the tag, count or size breaks the grammar, a coordinate is NaN or infinite, or a
// normal is neither zero nor of unit length (|n| within 1e-6 of 1).
Result<geometry::Mesh> decode_canonical_mesh(std::span<const std::uint8_t> bytes);

}  // namespace caustics::jobs
