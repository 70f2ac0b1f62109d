// SPDX-License-Identifier: Apache-2.0
// Photon-oracle scenes for the two-bounce tests: objects with a material, the same
// triangles in the bounder's edge form, a light and a receiver; seeded parallel photon
// batches (tests/support/photon_oracle.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "tests/support/photon_oracle.h"

namespace caustics::testing {

struct SceneObject {
    geometry::Mesh mesh;
    PhotonMaterial material = PhotonMaterial::dielectric;
    double ior = 1.5;
};

// A photon scene and the same (non-degenerate) triangles in edge form, in one order.
struct PairScene {
    std::string name;
    Vec3 light{0.0};
    geometry::Receiver receiver;
    std::vector<PhotonTriangle> photon;
    std::vector<bounds::SpecularTriangle> tris;  // tris[k] is photon[k]
    Vec3 lo{1e300}, hi{-1e300};                  // bounding box of the objects
};

PairScene make_scene(const std::string& name, const std::vector<SceneObject>& objects,
                     const Vec3& light, const geometry::Receiver& receiver);

// The floor y = 0, x, z in [-3, 3], facing +y (edge_u x edge_v = +y).
geometry::Receiver floor_receiver();

// Loads an OBJ and translates it; throws std::runtime_error with the loader's message.
geometry::Mesh load_translated(const std::filesystem::path& path, const Vec3& offset);

// A planar res x res grid mirror in the plane x = x0 (y in [0.5, 2.5], z in [-1, 1]),
// facing `facing` (+1: +x) with curved shading normals (a convex bulge: n ~ (facing,
// bulge (y - 1.5), bulge z)); g along the facing direction.
geometry::Mesh grid_mirror(double x0, double facing, int res, double bulge = 0.25);

// Traces `count` photons (seeded per chunk of 1000, all cores) towards the bounding
// sphere of the objects; the result does not depend on the thread count.
std::vector<PhotonPath> trace_photons(const PairScene& s, std::size_t count, std::uint64_t seed,
                                      const PhotonOptions& options);

}  // namespace caustics::testing
