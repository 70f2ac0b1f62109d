// SPDX-License-Identifier: Apache-2.0
// Specular chains (R, T, RR, RT, TR, TT) and the "auto" analysis of which ones a scene
// needs.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry/mesh.h"

namespace caustics::scene {

struct Scene;

// Specular events from the light, in this canonical order (CONTRACT.md).
enum class Chain { R, T, RR, RT, TR, TT };

inline constexpr Chain k_all_chains[] = {Chain::R,  Chain::T,  Chain::RR,
                                         Chain::RT, Chain::TR, Chain::TT};

// Returns "R", "T", "RR", "RT", "TR" or "TT".
std::string_view chain_name(Chain chain);
// Returns the chain named exactly `name` (case-sensitive), or nullopt.
std::optional<Chain> parse_chain(std::string_view name);

// The chains to precompute and trace, in canonical order, each with the reason it is
// needed; `notes` explains what is absent (e.g. "no receiver: no caustics").
struct EffectAnalysis {
    bool automatic = true;             // derived by analyze_effects, not an explicit list
    std::vector<Chain> chains;         // canonical order, no duplicates
    std::vector<std::string> reasons;  // reasons[k] explains chains[k]
    std::vector<std::string> notes;

    bool contains(Chain chain) const;
};

// Derives the chains from materials and geometry ("effects": "auto"):
// - no light, no receiver or no specular (conductor/dielectric) object with a usable
//   triangle -> no chain;
// - a conductor object -> R; a dielectric object -> T, plus TT if it is closed (every
//   position-welded edge shared by exactly two triangles), two_sided, or made of several
//   separate surfaces (welded connected components) of which one is closed or two can
//   see each other (e.g. slab.obj: front and back sheets with open sides). An open
//   single-surface dielectric (a water surface) gets T only;
// - two different specular objects A, B that can see each other (see can_see_each_other)
//   -> RR (both conductors), RT and TR (one of each), TT (both dielectrics).
// Conservative: a chain is left out only when it cannot carry light.
EffectAnalysis analyze_effects(const Scene& scene);

// Returns the analysis of an explicit list (already validated), with a note for each
// chain the scene has no material for.
EffectAnalysis explicit_effects(const Scene& scene, const std::vector<Chain>& chains);

// True when every edge (after welding positions that are bitwise equal) is shared by
// exactly two triangles. Zero-length edges are ignored; an empty mesh is not closed.
bool is_closed(const geometry::Mesh& mesh);

// Returns the connected components of the mesh (triangles connected through welded
// vertices), each as a mesh with the same positions array, in order of first triangle.
std::vector<geometry::Mesh> connected_components(const geometry::Mesh& mesh);

// Cheap conservative mutual visibility: true when some non-degenerate triangle of `a` has
// a corner of b's bounding box strictly on its front side and some triangle of `b` has a
// corner of a's box strictly on its front side. `*_any_side`: both sides count as front
// (dielectrics, two-sided objects); otherwise the front is the side the corner normals
// point to. False negatives are impossible for straight segments between the surfaces.
bool can_see_each_other(const geometry::Mesh& a, bool a_any_side, const geometry::Mesh& b,
                        bool b_any_side);

// Returns a multi-line description: the chain list, one line per reason and note.
std::string describe(const EffectAnalysis& analysis);

}  // namespace caustics::scene
