// SPDX-License-Identifier: Apache-2.0
// Auto mode behind a specular vertex (issue 11): a light-traced photon cannot reach the
// camera through the gold sheet, so the caustic seen in the sheet keeps weight 1 on the
// bounded side: pixels that see only the sheet are bitwise the bounded render's (same
// seed; MIS weights consume no random numbers), while directly seen receiver pixels are
// weighted (they differ), and the sheet's pixels do carry caustic light (more than the
// light tracer's image, which has none there).
#include <gtest/gtest.h>

#include <limits>

#include "client/render/renderer.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/auto_mode_fixture.h"

namespace caustics::render {
namespace {

using testing::AutoFixture;

// Returns, per pixel, whether its centre and its four corner rays all hit a specular
// object first (1), all a receiver first (2), or neither (0).
std::vector<int> pixel_kinds(const AutoFixture& f) {
    std::vector<int> kinds;
    const Camera& c = *f.camera;
    for (int y = 0; y < c.height(); ++y)
        for (int x = 0; x < c.width(); ++x) {
            int specular = 0, receiver = 0;
            for (const auto& [sx, sy] : {std::pair{0.5, 0.5}, {0.0, 0.0}, {0.999, 0.0},
                                         {0.0, 0.999}, {0.999, 0.999}}) {
                const Ray r = c.generate_ray(x, y, sx, sy);
                const auto hit = f.s->embree->intersect(
                    r.origin, r.direction, 0.0, std::numeric_limits<double>::infinity());
                if (!hit)
                    continue;
                const scene::Object& o = f.s->scene.objects[hit->object];
                specular += f.s->scene.materials[o.material].is_specular();
                receiver += o.receiver;
            }
            kinds.push_back(specular == 5 ? 1 : receiver == 5 ? 2 : 0);
        }
    return kinds;
}

TEST(AutoModeSpecular, ThroughTheSheetAutoIsBoundedAlone) {
    const AutoFixture f(testing::k_auto_reflect_scene, caustics::testing::wavy_sheet(6, 0.03));
    const std::uint64_t photons = 5000;
    const Integrator autom = f.integrator(RenderMode::automatic, photons);
    const Integrator bounded = f.integrator(RenderMode::bounded, 0);
    const Integrator plain = f.integrator(RenderMode::lighttrace, 0);
    RenderSettings s;
    s.spp = 16;
    s.seed = 21;
    s.threads = 2;
    s.progress = false;
    s.photons_per_pass = photons;
    auto a = render_image(*f.camera, autom, &*f.tracer, s);
    auto l = render_image(*f.camera, plain, &*f.tracer, s);
    s.photons_per_pass = 0;
    auto b = render_image(*f.camera, bounded, nullptr, s);
    ASSERT_TRUE(a && b && l);
    const std::vector<int> kinds = pixel_kinds(f);
    int sheet = 0, direct = 0, direct_differ = 0;
    double auto_sheet = 0.0, plain_sheet = 0.0;
    for (std::size_t p = 0; p < kinds.size(); ++p)
        for (std::size_t c = 0; c < 3; ++c) {
            const float va = a->films[0].mean.rgb[3 * p + c];
            const float vb = b->films[0].mean.rgb[3 * p + c];
            if (kinds[p] == 1) {
                sheet += c == 0;
                EXPECT_EQ(va, vb) << "sheet pixel " << p << " channel " << c;
                EXPECT_EQ(a->films[0].caustic.rgb[3 * p + c], 0.0f);
                auto_sheet += va;
                plain_sheet += l->films[0].mean.rgb[3 * p + c];
            } else if (kinds[p] == 2) {
                direct += c == 0;
                direct_differ += va != vb;
            }
        }
    std::printf("%d sheet pixels, %d direct receiver pixels (%d values differ from bounded)\n",
                sheet, direct, direct_differ);
    EXPECT_GE(sheet, 3);
    EXPECT_GE(direct, 6);
    EXPECT_GT(direct_differ, direct);  // MIS is at work on directly seen receiver points
    EXPECT_GT(auto_sheet, 1.05 * plain_sheet);  // the caustic seen in the sheet is there
}

}  // namespace
}  // namespace caustics::render
