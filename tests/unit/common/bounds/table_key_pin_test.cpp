// SPDX-License-Identifier: Apache-2.0
// Pins the cache keys and the serialized bytes of the tables of one fixed scene to the
// values the code gave before the table plan refactor (issue 15 item 3): a change of the
// key text, of the parameter list or order, or of the table bytes fails here. Update the
// pinned values only together with k_bounder_version or the table format version.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "common/bounds/table_compute.h"
#include "common/table/table_io.h"
#include "tests/support/test_scene.h"

namespace caustics::bounds {
namespace {

// A mirror and a glass ball, two lights, non-default alpha, sigma, min_box and tolerance:
// four tables (R and T for each light).
constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]},
             {"type": "point", "position": [-0.2, 0.4, 1.25], "intensity": [5, 5, 5]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.45},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plane_low.obj", "material": "mirror"},
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": 0.3, "translate": [0.3, -0.5, 2.2]}},
    {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": ["R", "T"], "grid_resolution": 32, "alpha": 2.5, "sigma": 2e-4,
               "min_box": 2e-2, "tolerance": 0.25}
})";

std::string hex(const table::TableKey& key) {
    static constexpr char k_digits[] = "0123456789abcdef";
    std::string out;
    for (std::uint8_t b : key) {
        out += k_digits[b >> 4];
        out += k_digits[b & 15];
    }
    return out;
}

// The trailing XXH3-64 of the serialized table (table_io.h grammar): it covers every byte.
std::uint64_t trailing_checksum(const std::vector<std::uint8_t>& bytes) {
    std::uint64_t v = 0;
    for (int k = 7; k >= 0; --k)
        v = (v << 8) | bytes[bytes.size() - 8 + static_cast<std::size_t>(k)];
    return v;
}

struct Pinned {
    const char* key;
    std::uint64_t checksum;
};

// Computed before the refactor (commit 61aea39) by this test.
constexpr Pinned k_pinned[] = {
    {"b80f4d16a279250be1b79682eb3841e9", 9161747699854274773ull},   // R, light 0
    {"3302f161856a029661f78418a053f774", 14101048732385638659ull},  // R, light 1
    {"482b6958d5d3c28f731f1b0fa713fea6", 14752715262469593551ull},  // T, light 0
    {"593817f85c5a6305b8d692158aa535a2", 18177789766266928476ull},  // T, light 1
};

TEST(TableKeyPin, KeysAndTableBytesOfAFixedSceneAreUnchanged) {
    const scene::Scene sc = caustics::testing::parse_test_scene(k_scene, "pin.json");
    ComputeOptions options;
    options.threads = 2;
    options.progress = false;
    auto result = compute_tables(sc, options);
    ASSERT_TRUE(result.has_value()) << result.error().message;
    ASSERT_EQ(result->tables.size(), std::size(k_pinned));
    for (std::size_t t = 0; t < result->tables.size(); ++t) {
        const table::Table& table = result->tables[t];
        const std::vector<std::uint8_t> bytes = table::serialize(table);
        EXPECT_EQ(hex(table.header().key), k_pinned[t].key) << "table " << t;
        EXPECT_EQ(trailing_checksum(bytes), k_pinned[t].checksum)
            << "table " << t << " (" << bytes.size() << " bytes)";
    }
}

}  // namespace
}  // namespace caustics::bounds
