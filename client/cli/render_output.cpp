// SPDX-License-Identifier: Apache-2.0
#include "client/cli/render_output.h"

#include <cstdio>
#include <fstream>
#include <iterator>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "common/scene/mesh_hash.h"

namespace caustics::cli {
namespace {

std::string hex(const std::uint8_t* bytes, std::size_t n) {
    static constexpr char k_digits[] = "0123456789abcdef";
    std::string out;
    for (std::size_t k = 0; k < n; ++k) {
        out.push_back(k_digits[bytes[k] >> 4]);
        out.push_back(k_digits[bytes[k] & 15]);
    }
    return out;
}

}  // namespace

Result<std::string> scene_hash(const std::filesystem::path& scene_path,
                               const scene::Scene& scene) {
    std::ifstream in(scene_path, std::ios::binary);
    if (!in)
        return fail(ErrorCode::io_error, scene_path.string() + ": cannot read the scene file");
    const std::string bytes((std::istreambuf_iterator<char>(in)),
                            std::istreambuf_iterator<char>());
    if (in.bad())
        return fail(ErrorCode::io_error, scene_path.string() + ": read failed");
    XXH3_state_t* state = XXH3_createState();
    if (!state)
        return fail(ErrorCode::internal, "scene hash: out of memory");
    static constexpr char k_tag[] = "caustics-scene-hash/1";  // hashed with its NUL
    XXH3_128bits_reset(state);
    XXH3_128bits_update(state, k_tag, sizeof k_tag);
    XXH3_128bits_update(state, bytes.data(), bytes.size());
    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
        const scene::MeshHash h = scene::hash_mesh(scene.mesh_of(o));
        XXH3_128bits_update(state, h.bytes.data(), h.bytes.size());
    }
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state));
    XXH3_freeState(state);
    return hex(canonical.digest, sizeof canonical.digest);
}

std::string map_output_path(const std::string& out, std::size_t receiver,
                            std::size_t receiver_count) {
    if (receiver_count == 1)
        return out;
    return out.substr(0, out.size() - 4) + "." + std::to_string(receiver) + ".exr";
}

image::ExrAttributes render_attributes(const RenderOptions& options,
                                       const render::RenderSettings& settings,
                                       const render::RenderResult& result,
                                       const render::FilmResult& film, const Provenance& p,
                                       int receiver) {
    image::ExrAttributes a;
    std::string keys;
    for (const table::Table* t : p.tables) {
        if (!keys.empty())
            keys += ",";
        keys += std::string(scene::chain_name(t->chain())) + "/" +
                std::to_string(t->header().light) + "/" +
                std::to_string(t->header().receiver) + "=" +
                hex(t->header().key.data(), t->header().key.size());
    }
    a.strings = {
        {"caustics_version", CAUSTICS_VERSION},
        {"scene", options.scene_path},
        {"scene_hash", p.scene_hash},
        {"mode", mode_name(options.mode)},
        {"gamma_mode", gamma_mode_name(options.gamma_mode)},
        {"seed", std::to_string(settings.seed)},
        {"table_keys", keys},
        {"tile", std::to_string(settings.tile.index) + "/" + std::to_string(settings.tile.count)},
        {"image", receiver < 0 ? "camera" : "irradiance-map"},
    };
    if (receiver >= 0)
        a.strings.emplace_back("receiver", std::to_string(receiver));
    if (options.mode == render::RenderMode::automatic)  // auto mode's MIS heuristic
        a.strings.emplace_back("mis", options.mis == render::MisHeuristic::power ? "power"
                                                                                 : "balance");
    a.numbers = {
        {"spp", result.passes},
        {"gamma", p.gamma},
        {"render_seconds", result.seconds},
        {"precompute_seconds", p.precompute_seconds},
        {"time_budget", settings.time_budget},
        {"tile_index", settings.tile.index},
        {"tile_count", settings.tile.count},
        {"tile_first_row", film.rows.first},
        {"tile_last_row", film.rows.last},
        {"photons_per_pass", static_cast<double>(result.photons_per_pass)},
    };
    return a;
}

namespace {

std::vector<std::pair<std::string, const image::Image*>> aovs_of(
    const render::FilmResult& film) {
    std::vector<std::pair<std::string, const image::Image*>> aovs;
    if (film.caustic.width > 0)
        aovs.emplace_back("caustic", &film.caustic);
    aovs.emplace_back("variance", &film.variance);
    return aovs;
}

}  // namespace

Result<std::filesystem::path> stage_film(const std::filesystem::path& path,
                                         const render::FilmResult& film,
                                         const image::ExrAttributes& attributes) {
    return image::stage_exr(path, film.mean, aovs_of(film), attributes);
}

}  // namespace caustics::cli
