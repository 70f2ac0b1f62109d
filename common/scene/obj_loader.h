// SPDX-License-Identifier: Apache-2.0
// Wavefront OBJ loading into geometry::Mesh, with errors naming file and line.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/util/result.h"

namespace caustics::scene {

// Parses OBJ text. Supported: `v x y z [w | r g b]`, `vn x y z`, `vt ...` (ignored but
// counted for index checks), `f` with corners `a`, `a/b`, `a//c`, `a/b/c` and negative
// (relative) indices; polygons are fan-triangulated, `f a b c d` -> (a b c), (a c d).
// Comments (`#` to end of line) and every other statement (g, o, s, mtllib, usemtl, l, p,
// ...) are ignored. Indices must refer to elements defined earlier in the file.
// Corners without a normal get the triangle's geometric normal (counted per face in
// stats.faces_without_normals); zero-length normals likewise (stats.zero_length_normals);
// degenerate triangles are flagged and counted, never removed.
// Fails (invalid_argument) with "<display_name>:<line>: <what>" on non-numeric or
// non-finite numbers, missing coordinates, bad indices (0, out of range, not a number),
// faces with fewer than 3 corners, and a file without faces.
Result<geometry::Mesh> parse_obj(std::string_view text, std::string_view display_name);

// Reads and parses an OBJ file; the display name is the path as given. Fails with
// not_found / io_error naming the path when it cannot be read.
Result<geometry::Mesh> load_obj(const std::filesystem::path& path);

// Returns the warnings to show for a loaded mesh (degenerate triangles, faces without
// normals, zero-length normals), one line each, naming mesh.name and the count.
std::vector<std::string> mesh_warnings(const geometry::Mesh& mesh);

// Reads a whole file into a string. Fails with not_found (missing or not a regular file)
// or io_error, naming `what` (e.g. "mesh file") and the path.
Result<std::string> read_text_file(const std::filesystem::path& path,
                                   std::string_view what);

}  // namespace caustics::scene
