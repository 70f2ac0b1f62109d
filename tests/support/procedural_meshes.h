// SPDX-License-Identifier: Apache-2.0
// Procedural specular meshes for hard bound cases (mirrors, wavy sheets, slivers, folds).
#pragma once

#include <string>
#include <vector>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "tests/support/forward_oracle.h"

// Convention: y is up. Every builder returns a finished geometry::Mesh (unit corner
// normals, degenerate flags set, one position per corner) whose geometric normal
// (P1 - P0) x (P2 - P0) points along the shading normals unless stated otherwise.
namespace caustics::testing {

// Returns a mesh of the given triangles (corners not shared). Corner normals are
// normalized; zero ones get the geometric normal (geometry::finalize_normals).
geometry::Mesh mesh_from_triangles(const std::vector<SpecularTriangle>& triangles,
                                   const std::string& name = "procedural");

// Returns a flat square mirror (2 triangles, flat normals) of side 2 * half_size centred
// at `center`, horizontal (normal +y) and then rotated by tilt_deg about the +x axis.
geometry::Mesh square_mirror(const Vec3& center, Real half_size, Real tilt_deg = 0.0);

// Returns a heightfield y = center.y + amplitude sin(k x') sin(k z'), x', z' in
// [-half_size, half_size] around center, k = 2 pi waves / (2 half_size), on a res x res
// quad grid (2 res^2 triangles) with the analytic (smooth) normals at the vertices.
geometry::Mesh wavy_sheet(int res, Real amplitude, Real half_size = 1.0,
                          const Vec3& center = Vec3(0.0), Real waves = 1.0);

// Returns one flat horizontal sliver: base from a to b (y = a.y plane assumed), apex at
// the base midpoint displaced by `height` in the horizontal direction perpendicular to
// it. height / |b - a| well above 1e-10 stays non-degenerate (e.g. 1e-6).
geometry::Mesh sliver_triangle(const Vec3& a, const Vec3& b, Real height);

// Returns one zero-area triangle (three collinear corners, flagged degenerate).
geometry::Mesh zero_area_triangle(const Vec3& a = Vec3(0.0),
                                  const Vec3& b = Vec3(1, 0, 0));

// Returns one horizontal triangle in y = 0 (corners (0,0,-1), (0,0,1), (1.2,0,0)) whose
// corner normals are +y except at (1.2,0,0): normalize(-tilt, 1, 0). Under a light far
// above (e.g. (0, 20, 0)) the reflected rays cross with spherical aberration: below the
// paraxial focus the map to a receiver plane folds (tilt = 2, receiver y = 0.3: fold
// near x = 0.42 on z = 0), so receiver points just inside the caustic have two
// solutions on the triangle (rays from x > ~0.8 point away from such a receiver).
geometry::Mesh folding_mirror(Real tilt = 2.0);

// Negates every corner normal in place (winding kept: shading normals now oppose g).
void flip_normals(geometry::Mesh& mesh);
// Swaps corners 1 and 2 of every triangle in place (g flips; normals kept).
void reverse_winding(geometry::Mesh& mesh);

// Uniform scaling about the origin by s > 0: positions, receiver origin and edges, light.
geometry::Mesh scaled(const geometry::Mesh& mesh, Real s);
geometry::Receiver scaled(const geometry::Receiver& receiver, Real s);
OracleSetup scaled(const OracleSetup& setup, Real s);
SpecularTriangle scaled(const SpecularTriangle& tri, Real s);

}  // namespace caustics::testing
