// SPDX-License-Identifier: Apache-2.0
// A scene the parser accepts is never refused by the cache service, and the other way
// round (issue 14, defect 7): for boundary values of every bound parameter, the scene
// parser (caustics.*) and the service's request check (validate_slice, params.*) agree.
#include <string>

#include <gtest/gtest.h>

#include "common/bounds/table_key.h"
#include "common/scene/scene.h"
#include "server/jobs/scene_slice.h"

namespace caustics {
namespace {

// A receiver under a gold quad (an R table), with `field: value` in "caustics".
std::string scene_with(const std::string& field, const std::string& value) {
    return R"({"format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0, 3, 0], "intensity": [1, 1, 1]}],
  "materials": {"gold": {"type": "conductor", "eta": [0.2, 0.4, 1.4], "k": [4, 2, 1.6]},
                "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"quad": {"origin": [-1, 1, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "gold"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}],
  "caustics": {")" + field + R"(": )" + value + "}}";
}

// The service's verdict on the same parameter: the slice of a valid scene with the one
// field set to `value`.
Result<void> service_verdict(const std::string& field, double value) {
    auto base = scene::parse_scene(scene_with("grid_resolution", "8"), ".", "base.json");
    EXPECT_TRUE(base.has_value()) << base.error().message;
    bounds::BoundParams params = bounds::bound_params_of(*base);
    if (field == "alpha") params.alpha = value;
    if (field == "sigma") params.sigma = value;
    if (field == "min_box") params.min_box = value;
    if (field == "tolerance") params.tolerance = value;
    const bounds::TableSpec spec{scene::Chain::R, 0, 0};
    return jobs::validate_slice(jobs::slice_of_scene(*base, spec, params));
}

struct Case {
    const char* field;
    const char* text;  // as written in the scene
    double value;
    bool accepted;
};

TEST(BoundParamsRule, SceneParserAndServiceAgreeOnTheBoundaries) {
    const Case cases[] = {
        {"alpha", "0.5", 0.5, false},   // (0, 1]: accepted by the parser before the fix
        {"alpha", "1", 1.0, false},     {"alpha", "1.0000001", 1.0000001, true},
        {"alpha", "2", 2.0, true},      {"sigma", "0", 0.0, false},
        {"sigma", "1e-300", 1e-300, true}, {"min_box", "0", 0.0, false},
        {"min_box", "1e-12", 1e-12, true}, {"min_box", "1", 1.0, true},
        {"min_box", "1.0000001", 1.0000001, false}, {"tolerance", "-1e-300", -1e-300, false},
        {"tolerance", "0", 0.0, true},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.field) + " = " + c.text);
        const auto parsed = scene::parse_scene(scene_with(c.field, c.text), ".", "s.json");
        const Result<void> service = service_verdict(c.field, c.value);
        EXPECT_EQ(parsed.has_value(), c.accepted)
            << (parsed ? "" : parsed.error().message);
        EXPECT_EQ(service.has_value(), c.accepted)
            << (service ? "" : service.error().message);
        if (!parsed) {
            EXPECT_NE(parsed.error().message.find(std::string("caustics.") + c.field),
                      std::string::npos)
                << parsed.error().message;
        }
        if (!service) {
            EXPECT_NE(service.error().message.find(std::string("params.") + c.field),
                      std::string::npos)
                << service.error().message;
        }
    }
}

TEST(BoundParamsRule, OneMessageForTheRule) {
    const auto parsed = scene::parse_scene(scene_with("alpha", "0.5"), ".", "s.json");
    ASSERT_FALSE(parsed.has_value());
    EXPECT_EQ(parsed.error().message, "s.json: caustics.alpha: must be > 1 (got 0.5)");
    const Result<void> service = service_verdict("alpha", 0.5);
    ASSERT_FALSE(service.has_value());
    EXPECT_EQ(service.error().message, "precompute spec: params.alpha: must be > 1");
}

}  // namespace
}  // namespace caustics
