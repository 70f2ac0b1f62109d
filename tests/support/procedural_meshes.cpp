// SPDX-License-Identifier: Apache-2.0
// Procedural specular meshes for hard bound cases (mirrors, wavy sheets, slivers, folds).
#include "tests/support/procedural_meshes.h"

#include <cmath>
#include <cstdint>
#include <utility>

#include <glm/geometric.hpp>

namespace caustics::testing {

namespace {

constexpr Real k_pi = 3.14159265358979323846;

// Rotation about +x by angle (radians): (x, y c - z s, y s + z c).
Vec3 rotate_x(const Vec3& p, Real angle) {
    const Real c = std::cos(angle), s = std::sin(angle);
    return Vec3(p.x, p.y * c - p.z * s, p.y * s + p.z * c);
}

}  // namespace

geometry::Mesh mesh_from_triangles(const std::vector<SpecularTriangle>& triangles,
                                   const std::string& name) {
    geometry::Mesh mesh;
    mesh.name = name;
    for (const SpecularTriangle& t : triangles) {
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        for (const Vec3& p : t.p)
            mesh.positions.push_back(p);
        mesh.triangles.push_back({base, base + 1, base + 2});
        mesh.corner_normals.push_back(t.n);
    }
    geometry::update_degenerate_flags(mesh);
    geometry::finalize_normals(mesh, {});
    return mesh;
}

geometry::Mesh square_mirror(const Vec3& center, Real half_size, Real tilt_deg) {
    const Real a = tilt_deg * k_pi / 180.0;
    const Real h = half_size;
    auto corner = [&](Real x, Real z) { return center + rotate_x(Vec3(x, 0.0, z), a); };
    const Vec3 n = rotate_x(Vec3(0.0, 1.0, 0.0), a);
    // (x-, z-), (x-, z+), (x+, z-): g = +z x +x = +y before rotation.
    const Vec3 p00 = corner(-h, -h), p01 = corner(-h, h), p10 = corner(h, -h);
    const Vec3 p11 = corner(h, h);
    return mesh_from_triangles({SpecularTriangle{{p00, p01, p10}, {n, n, n}},
                                SpecularTriangle{{p10, p01, p11}, {n, n, n}}},
                               "square_mirror");
}

geometry::Mesh wavy_sheet(int res, Real amplitude, Real half_size, const Vec3& center,
                          Real waves) {
    const Real k = 2.0 * k_pi * waves / (2.0 * half_size);
    auto vertex = [&](int i, int j, Vec3& p, Vec3& n) {
        const Real x = -half_size + 2.0 * half_size * i / res;
        const Real z = -half_size + 2.0 * half_size * j / res;
        const Real y = amplitude * std::sin(k * x) * std::sin(k * z);
        const Real dydx = amplitude * k * std::cos(k * x) * std::sin(k * z);
        const Real dydz = amplitude * k * std::sin(k * x) * std::cos(k * z);
        p = center + Vec3(x, y, z);
        n = glm::normalize(Vec3(-dydx, 1.0, -dydz));
    };
    std::vector<SpecularTriangle> tris;
    for (int i = 0; i < res; ++i) {
        for (int j = 0; j < res; ++j) {
            Vec3 p00, p10, p01, p11, n00, n10, n01, n11;
            vertex(i, j, p00, n00);
            vertex(i + 1, j, p10, n10);
            vertex(i, j + 1, p01, n01);
            vertex(i + 1, j + 1, p11, n11);
            // i runs along x, j along z: (00, 01, 10) and (10, 01, 11) face +y.
            tris.push_back(SpecularTriangle{{p00, p01, p10}, {n00, n01, n10}});
            tris.push_back(SpecularTriangle{{p10, p01, p11}, {n10, n01, n11}});
        }
    }
    return mesh_from_triangles(tris, "wavy_sheet");
}

geometry::Mesh sliver_triangle(const Vec3& a, const Vec3& b, Real height) {
    const Vec3 base = b - a;
    Vec3 side = glm::normalize(glm::cross(Vec3(0.0, 1.0, 0.0), base));  // horizontal
    const Vec3 apex = 0.5 * (a + b) + height * side;
    // Orient so that g points to +y.
    SpecularTriangle t{{a, b, apex}, {Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)}};
    if (t.geometric_normal().y < 0.0)
        std::swap(t.p[1], t.p[2]);
    return mesh_from_triangles({t}, "sliver");
}

geometry::Mesh zero_area_triangle(const Vec3& a, const Vec3& b) {
    const Vec3 n(0.0, 1.0, 0.0);
    return mesh_from_triangles({SpecularTriangle{{a, b, 0.5 * (a + b)}, {n, n, n}}},
                               "zero_area");
}

geometry::Mesh folding_mirror(Real tilt) {
    const Vec3 up(0.0, 1.0, 0.0);
    // (P1 - P0) x (P2 - P0) = (0,0,2) x (1.2,0,1) = (0, 2.4, 0).
    return mesh_from_triangles(
        {SpecularTriangle{{Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(1.2, 0, 0)},
                          {up, up, glm::normalize(Vec3(-tilt, 1.0, 0.0))}}},
        "folding_mirror");
}

void flip_normals(geometry::Mesh& mesh) {
    for (auto& corners : mesh.corner_normals)
        for (Vec3& n : corners)
            n = -n;
}

void reverse_winding(geometry::Mesh& mesh) {
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
        std::swap(mesh.corner_normals[t][1], mesh.corner_normals[t][2]);
    }
}

geometry::Mesh scaled(const geometry::Mesh& mesh, Real s) {
    geometry::Mesh out = mesh;
    for (Vec3& p : out.positions)
        p *= s;
    geometry::update_degenerate_flags(out);
    return out;
}

geometry::Receiver scaled(const geometry::Receiver& receiver, Real s) {
    return geometry::Receiver{s * receiver.origin, s * receiver.edge_u,
                              s * receiver.edge_v};
}

OracleSetup scaled(const OracleSetup& setup, Real s) {
    OracleSetup out = setup;
    out.light = s * setup.light;
    out.receiver = scaled(setup.receiver, s);
    return out;
}

SpecularTriangle scaled(const SpecularTriangle& tri, Real s) {
    SpecularTriangle out = tri;
    for (Vec3& p : out.p)
        p *= s;
    return out;
}

}  // namespace caustics::testing
