// SPDX-License-Identifier: Apache-2.0
// Photon-oracle scenes for the two-bounce tests (photon_scene.h).
#include "tests/support/photon_scene.h"

#include <algorithm>
#include <random>
#include <stdexcept>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "common/geometry/transform.h"
#include "common/scene/obj_loader.h"
#include "common/util/parallel.h"
#include "tests/support/procedural_meshes.h"

namespace caustics::testing {

geometry::Receiver floor_receiver() {
    return geometry::Receiver{Vec3(-3.0, 0.0, -3.0), Vec3(0.0, 0.0, 6.0), Vec3(6.0, 0.0, 0.0)};
}

PairScene make_scene(const std::string& name, const std::vector<SceneObject>& objects,
                     const Vec3& light, const geometry::Receiver& receiver) {
    PairScene s;
    s.name = name;
    s.light = light;
    s.receiver = receiver;
    for (const SceneObject& o : objects) {
        const auto ids = append_mesh(s.photon, o.mesh, o.material, o.ior);
        for (std::uint32_t t : ids) {
            s.tris.push_back(bounds::specular_triangle_of(o.mesh, t));
            for (int k = 0; k < 3; ++k) {
                s.lo = glm::min(s.lo, o.mesh.position(t, k));
                s.hi = glm::max(s.hi, o.mesh.position(t, k));
            }
        }
    }
    return s;
}

geometry::Mesh load_translated(const std::filesystem::path& path, const Vec3& offset) {
    auto mesh = scene::load_obj(path);
    if (!mesh)
        throw std::runtime_error(mesh.error().message);
    geometry::apply_transform(*mesh, geometry::Transform::translate(offset));
    return std::move(*mesh);
}

geometry::Mesh grid_mirror(double x0, double facing, int res, double bulge) {
    auto vertex = [&](int i, int j, Vec3& p, Vec3& n) {
        const double y = 0.5 + 2.0 * i / res, z = -1.0 + 2.0 * j / res;
        p = Vec3(x0, y, z);
        n = glm::normalize(Vec3(facing, bulge * (y - 1.5), bulge * z));
    };
    std::vector<SpecularTriangle> tris;
    for (int i = 0; i < res; ++i)
        for (int j = 0; j < res; ++j) {
            Vec3 p[4], n[4];
            vertex(i, j, p[0], n[0]);
            vertex(i + 1, j, p[1], n[1]);
            vertex(i, j + 1, p[2], n[2]);
            vertex(i + 1, j + 1, p[3], n[3]);
            SpecularTriangle a{{p[0], p[1], p[2]}, {n[0], n[1], n[2]}};
            SpecularTriangle b{{p[1], p[3], p[2]}, {n[1], n[3], n[2]}};
            for (auto* t : {&a, &b})
                if (glm::dot(t->geometric_normal(), Vec3(facing, 0, 0)) < 0.0) {
                    std::swap(t->p[1], t->p[2]);
                    std::swap(t->n[1], t->n[2]);
                }
            tris.push_back(a);
            tris.push_back(b);
        }
    return mesh_from_triangles(tris, "grid_mirror");
}

std::vector<PhotonPath> trace_photons(const PairScene& s, std::size_t count, std::uint64_t seed,
                                      const PhotonOptions& options) {
    const Vec3 centre = 0.5 * (s.lo + s.hi);
    const double radius = 0.5 * glm::length(s.hi - s.lo) * 1.01;
    std::vector<PhotonPath> paths(count);
    constexpr std::size_t k_chunk = 1000;
    parallel_for(
        (count + k_chunk - 1) / k_chunk, default_thread_count(), [&](std::size_t c, int) {
            std::mt19937_64 rng(seed * 1000003 + c);
            std::uniform_real_distribution<double> xi(0.0, 1.0);
            for (std::size_t k = c * k_chunk; k < std::min(count, (c + 1) * k_chunk); ++k) {
                const Vec3 d =
                    direction_towards_sphere(s.light, centre, radius, xi(rng), xi(rng));
                paths[k] = trace_photon(s.photon, s.light, d, s.receiver, options);
            }
        });
    return paths;
}

}  // namespace caustics::testing
