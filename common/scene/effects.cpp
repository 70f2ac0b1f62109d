// SPDX-License-Identifier: Apache-2.0
// Effect analysis: which specular chains a scene calls for, with reasons.
#include "common/scene/effects.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/scene/scene.h"

namespace caustics::scene {

std::string_view chain_name(Chain chain) {
    switch (chain) {
    case Chain::R: return "R";
    case Chain::T: return "T";
    case Chain::RR: return "RR";
    case Chain::RT: return "RT";
    case Chain::TR: return "TR";
    case Chain::TT: return "TT";
    }
    return "?";
}

std::optional<Chain> parse_chain(std::string_view name) {
    for (Chain c : k_all_chains)
        if (chain_name(c) == name)
            return c;
    return std::nullopt;
}

bool EffectAnalysis::contains(Chain chain) const {
    return std::find(chains.begin(), chains.end(), chain) != chains.end();
}

namespace {

// Welds positions by their exact bits (-0.0 as +0.0): returns a vertex id per corner.
std::vector<std::array<std::uint32_t, 3>> welded_corners(const geometry::Mesh& mesh) {
    std::map<std::array<std::uint64_t, 3>, std::uint32_t> ids;
    std::vector<std::array<std::uint32_t, 3>> out(mesh.triangle_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = mesh.position(t, k);
            std::array<std::uint64_t, 3> key{};
            for (int c = 0; c < 3; ++c)
                key[static_cast<std::size_t>(c)] =
                    std::bit_cast<std::uint64_t>(p[c] + 0.0);
            out[t][static_cast<std::size_t>(k)] =
                ids.emplace(key, static_cast<std::uint32_t>(ids.size())).first->second;
        }
    return out;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

}  // namespace

bool is_closed(const geometry::Mesh& mesh) {
    if (mesh.triangle_count() == 0)
        return false;
    const auto corners = welded_corners(mesh);
    std::unordered_map<std::uint64_t, int> edge_count;
    for (const auto& v : corners) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint32_t a = v[k], b = v[(k + 1) % 3];
            if (a == b)
                continue;  // zero-length edge
            const std::uint64_t key =
                (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            ++edge_count[key];
        }
    }
    if (edge_count.empty())
        return false;
    return std::all_of(edge_count.begin(), edge_count.end(),
                       [](const auto& e) { return e.second == 2; });
}

std::vector<geometry::Mesh> connected_components(const geometry::Mesh& mesh) {
    const auto corners = welded_corners(mesh);
    std::uint32_t vertex_count = 0;
    for (const auto& v : corners)
        for (std::uint32_t id : v)
            vertex_count = std::max(vertex_count, id + 1);
    std::vector<std::uint32_t> parent(vertex_count);
    for (std::uint32_t k = 0; k < vertex_count; ++k)
        parent[k] = k;
    for (const auto& v : corners) {
        parent[find_root(parent, v[1])] = find_root(parent, v[0]);
        parent[find_root(parent, v[2])] = find_root(parent, v[0]);
    }
    std::map<std::uint32_t, std::size_t> component_of_root;
    std::vector<geometry::Mesh> out;
    for (std::size_t t = 0; t < corners.size(); ++t) {
        const std::uint32_t root = find_root(parent, corners[t][0]);
        const auto [it, inserted] = component_of_root.emplace(root, out.size());
        if (inserted) {
            out.emplace_back();
            out.back().name = mesh.name;
            out.back().positions = mesh.positions;
        }
        geometry::Mesh& c = out[it->second];
        c.triangles.push_back(mesh.triangles[t]);
        c.corner_normals.push_back(mesh.corner_normals[t]);
        c.degenerate.push_back(mesh.degenerate[t]);
        c.stats.degenerate_triangles += mesh.degenerate[t];
    }
    return out;
}

namespace {

// True when some non-degenerate triangle of `mesh` has a corner of `box` strictly on its
// front side (either side when any_side). The front is the side of the geometric normal
// oriented along the sum of the corner normals; with no usable corner normals, either.
bool front_side_contains(const geometry::Mesh& mesh, bool any_side,
                         const geometry::Aabb& box) {
    if (box.empty)
        return false;
    Vec3 corners[8];
    for (int k = 0; k < 8; ++k)
        corners[k] =
            Vec3((k & 1) ? box.upper.x : box.lower.x, (k & 2) ? box.upper.y : box.lower.y,
                 (k & 4) ? box.upper.z : box.lower.z);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        if (mesh.is_degenerate(t))
            continue;
        const geometry::Triangle tri = mesh.triangle(t);
        Vec3 n = tri.unit_normal();
        const Vec3 shading = mesh.normal(t, 0) + mesh.normal(t, 1) + mesh.normal(t, 2);
        bool either = any_side;
        const Real d = glm::dot(n, shading);
        if (d < 0.0)
            n = -n;
        else if (!(d > 0.0))
            either = true;
        // Tolerance: relative to the size of the configuration, so coplanar is "no".
        const Real scale = glm::length(tri.p0) + glm::length(box.upper - box.lower) +
                           glm::length(box.lower) + std::sqrt(tri.longest_edge_squared());
        const Real eps = 1e-12 * scale;
        for (const Vec3& c : corners) {
            const Real s = glm::dot(n, c - tri.p0);
            if (s > eps || (either && s < -eps))
                return true;
        }
    }
    return false;
}

}  // namespace

bool can_see_each_other(const geometry::Mesh& a, bool a_any_side, const geometry::Mesh& b,
                        bool b_any_side) {
    return front_side_contains(a, a_any_side, geometry::bounds(b)) &&
           front_side_contains(b, b_any_side, geometry::bounds(a));
}

namespace {

std::string object_label(const Scene& scene, std::size_t i) {
    const Object& o = scene.objects[i];
    std::string s = "objects[" + std::to_string(i) + "] (";
    s += o.kind == ObjectKind::mesh ? o.mesh_source : std::string("quad");
    s += ", material \"" + scene.materials[o.material].name + "\")";
    return s;
}

void add_reason(std::map<Chain, std::string>& reasons, Chain chain,
                const std::string& why) {
    std::string& r = reasons[chain];
    r += (r.empty() ? "" : "; ") + why;
}

EffectAnalysis assemble(std::map<Chain, std::string> reasons,
                        std::vector<std::string> notes, bool automatic) {
    EffectAnalysis a;
    a.automatic = automatic;
    for (Chain c : k_all_chains) {
        const auto it = reasons.find(c);
        if (it == reasons.end())
            continue;
        a.chains.push_back(c);
        a.reasons.push_back(it->second);
    }
    a.notes = std::move(notes);
    return a;
}

}  // namespace

namespace {

// Components beyond this count are not tested pairwise: TT is assumed (conservative).
constexpr std::size_t k_max_tested_components = 16;

// Returns why an open dielectric mesh needs TT on its own (" has N surfaces ...": a
// closed component, or two welded components that can see each other), or "".
std::string self_tt_reason(const geometry::Mesh& mesh) {
    const std::vector<geometry::Mesh> parts = connected_components(mesh);
    if (parts.size() < 2)
        return "";
    const std::string n = std::to_string(parts.size());
    if (parts.size() > k_max_tested_components)
        return " is a dielectric with " + n + " separate surfaces (not tested pairwise)";
    for (const geometry::Mesh& part : parts)
        if (part.usable_triangle_count() > 0 && is_closed(part))
            return " is a dielectric with a closed part";
    for (std::size_t a = 0; a < parts.size(); ++a)
        for (std::size_t b = a + 1; b < parts.size(); ++b)
            if (parts[a].usable_triangle_count() > 0 &&
                parts[b].usable_triangle_count() > 0 &&
                can_see_each_other(parts[a], true, parts[b], true))
                return " is a dielectric whose " + n +
                       " separate surfaces (welded components) can see each other";
    return "";
}

}  // namespace

EffectAnalysis analyze_effects(const Scene& scene) {
    std::map<Chain, std::string> reasons;
    std::vector<std::string> notes;
    if (scene.lights.empty() && scene.area_lights.empty()) {
        notes.push_back("no light: no caustics");
        return assemble({}, notes, true);
    }
    if (scene.receivers.empty()) {
        notes.push_back("no receiver (quad with \"receiver\": true): no caustics");
        return assemble({}, notes, true);
    }
    std::vector<std::size_t> specular;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Material& m = scene.material_of(i);
        if (!m.is_specular())
            continue;
        if (scene.mesh_of(i).usable_triangle_count() == 0) {
            notes.push_back(object_label(scene, i) + " has no usable triangle: ignored");
            continue;
        }
        specular.push_back(i);
    }
    if (specular.empty()) {
        notes.push_back("no specular (conductor or dielectric) object: no caustics");
        return assemble({}, notes, true);
    }
    for (std::size_t i : specular) {
        const Object& o = scene.objects[i];
        const std::string label = object_label(scene, i);
        if (scene.material_of(i).type == MaterialType::conductor) {
            add_reason(reasons, Chain::R, label + " is a conductor");
        } else {
            add_reason(reasons, Chain::T, label + " is a dielectric");
            if (o.two_sided) {
                add_reason(reasons, Chain::TT, label + " is a two-sided dielectric");
            } else if (is_closed(scene.mesh_of(i))) {
                add_reason(reasons, Chain::TT, label + " is a closed dielectric");
            } else if (const std::string why = self_tt_reason(scene.mesh_of(i));
                       !why.empty()) {
                add_reason(reasons, Chain::TT, label + why);
            } else {
                notes.push_back(label + " is an open one-sided dielectric surface: no TT "
                                        "through it alone (list \"TT\" explicitly if "
                                        "needed)");
            }
        }
    }
    for (std::size_t x = 0; x < specular.size(); ++x) {
        for (std::size_t y = x + 1; y < specular.size(); ++y) {
            const std::size_t i = specular[x], j = specular[y];
            const bool ci = scene.material_of(i).type == MaterialType::conductor;
            const bool cj = scene.material_of(j).type == MaterialType::conductor;
            const bool any_i = !ci || scene.objects[i].two_sided;
            const bool any_j = !cj || scene.objects[j].two_sided;
            const std::string pair =
                object_label(scene, i) + " and " + object_label(scene, j);
            if (!can_see_each_other(scene.mesh_of(i), any_i, scene.mesh_of(j), any_j)) {
                notes.push_back(pair + " cannot see each other: no two-bounce chain "
                                       "between them");
                continue;
            }
            const std::string why = pair + " can see each other";
            if (ci && cj) {
                add_reason(reasons, Chain::RR, why);
            } else if (ci != cj) {
                add_reason(reasons, Chain::RT, why);
                add_reason(reasons, Chain::TR, why);
            } else {
                add_reason(reasons, Chain::TT, why);
            }
        }
    }
    return assemble(std::move(reasons), std::move(notes), true);
}

EffectAnalysis explicit_effects(const Scene& scene, const std::vector<Chain>& chains) {
    std::map<Chain, std::string> reasons;
    std::vector<std::string> notes;
    bool conductor = false, dielectric = false;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        conductor = conductor || scene.material_of(i).type == MaterialType::conductor;
        dielectric = dielectric || scene.material_of(i).type == MaterialType::dielectric;
    }
    for (Chain c : chains) {
        reasons[c] = "listed in caustics.effects";
        const std::string_view name = chain_name(c);
        const bool needs_r = name.find('R') != std::string_view::npos;
        const bool needs_t = name.find('T') != std::string_view::npos;
        if ((needs_r && !conductor) || (needs_t && !dielectric))
            notes.push_back(
                "chain " + std::string(name) + " is listed but the scene has no " +
                (needs_r && !conductor ? "conductor" : "dielectric") + " object");
    }
    if (scene.receivers.empty() && !chains.empty())
        notes.push_back("chains are listed but the scene has no receiver");
    return assemble(std::move(reasons), std::move(notes), false);
}

std::string describe(const EffectAnalysis& analysis) {
    std::string s = analysis.automatic ? "effects (auto): [" : "effects (explicit): [";
    for (std::size_t k = 0; k < analysis.chains.size(); ++k)
        s += (k ? ", " : "") + std::string(chain_name(analysis.chains[k]));
    s += "]\n";
    for (std::size_t k = 0; k < analysis.chains.size(); ++k)
        s += "  " + std::string(chain_name(analysis.chains[k])) + ": " +
             analysis.reasons[k] + "\n";
    for (const std::string& note : analysis.notes)
        s += "  note: " + note + "\n";
    return s;
}

}  // namespace caustics::scene
