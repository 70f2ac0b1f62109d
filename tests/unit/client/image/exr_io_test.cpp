// SPDX-License-Identifier: Apache-2.0
// Tests for exr_io: bit-exact round trips, AOV layers, attributes, failures that leave
// no file, unreadable input, and the PNG preview.
#include "client/image/exr_io.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

namespace caustics::image {
namespace {

namespace fs = std::filesystem;

class ExrIo : public testing::Test {
  protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() /
                ("caustics_exr_io_test_" + std::to_string(::getpid()) + "_" +
                 testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override {
        std::error_code ec;
        fs::permissions(m_dir, fs::perms::owner_all, ec);
        fs::remove_all(m_dir, ec);
    }
    // Returns the names of the files in the temp dir.
    std::vector<std::string> listing() const {
        std::vector<std::string> names;
        for (const auto& entry : fs::directory_iterator(m_dir))
            names.push_back(entry.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
    fs::path m_dir;
};

// An image of random bit patterns (every float class, NaNs included) with the special
// values 0, -0, the smallest subnormal, FLT_MAX and +-inf at the start.
Image random_image(int width, int height, std::uint64_t seed) {
    Image image = Image::zeros(width, height);
    std::mt19937 rng(static_cast<std::mt19937::result_type>(seed));
    for (float& v : image.rgb)
        v = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    const float specials[] = {0.0f,
                              -0.0f,
                              std::numeric_limits<float>::denorm_min(),
                              1e-40f,
                              std::numeric_limits<float>::max(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              1.0f,
                              0.1f,
                              65504.0f,
                              3e38f,
                              std::numeric_limits<float>::quiet_NaN()};
    for (std::size_t k = 0; k < std::size(specials) && k < image.rgb.size(); ++k)
        image.rgb[k] = specials[k];
    return image;
}

bool bit_equal(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size() &&
           std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void dump(const fs::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST_F(ExrIo, BitExactRoundTrip) {
    for (auto [w, h] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{256, 3}}) {
        const Image image = random_image(w, h, static_cast<std::uint64_t>(w * 1000 + h));
        const fs::path path = m_dir / "rgb.exr";
        auto written = write_exr(path, image, {}, {});
        ASSERT_TRUE(written) << written.error().message;
        auto read = read_exr(path);
        ASSERT_TRUE(read) << read.error().message;
        EXPECT_TRUE(bit_equal(read->rgb, image)) << w << "x" << h;
        EXPECT_TRUE(read->aovs.empty());
        EXPECT_TRUE(read->attributes.strings.empty());
        EXPECT_TRUE(read->attributes.numbers.empty());
    }
    EXPECT_EQ(listing(), std::vector<std::string>{"rgb.exr"}); // no temp left over
}

TEST_F(ExrIo, AovLayersRoundTrip) {
    const Image rgb = random_image(20, 10, 1);
    const Image caustic = random_image(20, 10, 2);
    const Image samples = random_image(20, 10, 3);
    const fs::path path = m_dir / "layers.exr";
    ASSERT_TRUE(write_exr(path, rgb, {{"samples", &samples}, {"caustic", &caustic}}, {}));
    auto read = read_exr(path);
    ASSERT_TRUE(read) << read.error().message;
    EXPECT_TRUE(bit_equal(read->rgb, rgb));
    ASSERT_EQ(read->aovs.size(), 2u);
    EXPECT_EQ(read->aovs[0].first, "caustic");
    EXPECT_TRUE(bit_equal(read->aovs[0].second, caustic));
    EXPECT_EQ(read->aovs[1].first, "samples");
    EXPECT_TRUE(bit_equal(read->aovs[1].second, samples));
}

TEST_F(ExrIo, AttributesRoundTrip) {
    ExrAttributes attributes;
    attributes.strings = {{"scene_hash", "9f86d081884c7d65"},
                          {"empty", ""},
                          {"unicode", "caust\xc3\xafque \xe2\x88\x91"},
                          {"long", std::string(10000, 'x')}};
    attributes.numbers = {
        {"spp", 64},      {"gamma", 100},
        {"tiny", 5e-324}, {"negative_zero", -0.0},
        {"huge", 1e300},  {"inf", std::numeric_limits<double>::infinity()},
        {"time_s", 0.1}};
    const fs::path path = m_dir / "attributes.exr";
    ASSERT_TRUE(write_exr(path, random_image(4, 4, 5), {}, attributes));
    auto read = read_exr(path);
    ASSERT_TRUE(read) << read.error().message;
    ExrAttributes sorted = attributes;
    std::sort(sorted.strings.begin(), sorted.strings.end());
    std::sort(sorted.numbers.begin(), sorted.numbers.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    EXPECT_EQ(read->attributes.strings, sorted.strings);
    ASSERT_EQ(read->attributes.numbers.size(), sorted.numbers.size());
    for (std::size_t k = 0; k < sorted.numbers.size(); ++k) {
        EXPECT_EQ(read->attributes.numbers[k].first, sorted.numbers[k].first);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(read->attributes.numbers[k].second),
                  std::bit_cast<std::uint64_t>(sorted.numbers[k].second));
    }
}

TEST_F(ExrIo, BadArgumentsAreRejectedAndWriteNothing) {
    const Image good = random_image(4, 3, 1);
    const Image other = random_image(3, 4, 2);
    Image broken = good;
    broken.rgb.pop_back();
    const fs::path path = m_dir / "bad.exr";
    struct Case {
        const char* what;
        Result<void> result;
    };
    ExrAttributes reserved;
    reserved.strings = {{"compression", "none"}};
    ExrAttributes repeated;
    repeated.strings = {{"spp", "64"}};
    repeated.numbers = {{"spp", 64}};
    ExrAttributes unnamed;
    unnamed.numbers = {{"", 1}};
    const Case cases[] = {
        {"empty image", write_exr(path, Image{}, {}, {})},
        {"short pixel vector", write_exr(path, broken, {}, {})},
        {"AOV size", write_exr(path, good, {{"caustic", &other}}, {})},
        {"AOV null", write_exr(path, good, {{"caustic", nullptr}}, {})},
        {"AOV dot", write_exr(path, good, {{"a.b", &good}}, {})},
        {"AOV empty name", write_exr(path, good, {{"", &good}}, {})},
        {"AOV repeated", write_exr(path, good, {{"x", &good}, {"x", &good}}, {})},
        {"reserved attribute", write_exr(path, good, {}, reserved)},
        {"repeated attribute", write_exr(path, good, {}, repeated)},
        {"unnamed attribute", write_exr(path, good, {}, unnamed)},
        {"directory name", write_exr(m_dir / "", good, {}, {})},
    };
    for (const Case& c : cases) {
        ASSERT_FALSE(c.result) << c.what;
        EXPECT_EQ(c.result.error().code, ErrorCode::invalid_argument) << c.what;
        EXPECT_NE(c.result.error().message.find(m_dir.string()), std::string::npos)
            << c.what << ": " << c.result.error().message;
    }
    EXPECT_TRUE(listing().empty());
}

TEST_F(ExrIo, UnwritablePathGivesAClearErrorAndNoFile) {
    const Image image = random_image(8, 8, 3);
    const fs::path missing = m_dir / "no_such_dir" / "out.exr";
    auto result = write_exr(missing, image, {}, {});
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, ErrorCode::io_error);
    EXPECT_NE(result.error().message.find(missing.string()), std::string::npos)
        << result.error().message;
    EXPECT_FALSE(fs::exists(missing));

    // The target is a non-empty directory: the rename fails, the temp file is removed.
    fs::create_directories(m_dir / "taken" / "child");
    result = write_exr(m_dir / "taken", image, {}, {});
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, ErrorCode::io_error);
    EXPECT_TRUE(fs::is_directory(m_dir / "taken"));
    EXPECT_EQ(listing(), std::vector<std::string>{"taken"});

    // A read-only folder (meaningless as root, which may write anyway).
    if (::geteuid() != 0) {
        fs::create_directories(m_dir / "ro");
        fs::permissions(m_dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        result = write_exr(m_dir / "ro" / "out.exr", image, {}, {});
        EXPECT_FALSE(result);
        fs::permissions(m_dir / "ro", fs::perms::owner_all);
        EXPECT_TRUE(fs::is_empty(m_dir / "ro"));
    }
}

TEST_F(ExrIo, FailedWriteKeepsTheOldFile) {
    const fs::path path = m_dir / "keep.exr";
    const Image first = random_image(6, 5, 1);
    ASSERT_TRUE(write_exr(path, first, {}, {}));
    const Image second = random_image(6, 5, 2);
    ASSERT_TRUE(write_exr(path, second, {}, {})); // overwrite works
    auto read = read_exr(path);
    ASSERT_TRUE(read);
    EXPECT_TRUE(bit_equal(read->rgb, second));
    const Image mismatched = random_image(2, 2, 3);
    EXPECT_FALSE(write_exr(path, second, {{"caustic", &mismatched}}, {}));
    read = read_exr(path);
    ASSERT_TRUE(read);
    EXPECT_TRUE(bit_equal(read->rgb, second));
    EXPECT_EQ(listing(), std::vector<std::string>{"keep.exr"});
}

TEST_F(ExrIo, UnreadableFilesGiveErrorsNotCrashes) {
    auto missing = read_exr(m_dir / "missing.exr");
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, ErrorCode::not_found);
    EXPECT_NE(missing.error().message.find("missing.exr"), std::string::npos);

    dump(m_dir / "text.exr", "this is not an EXR file\n");
    auto text = read_exr(m_dir / "text.exr");
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, ErrorCode::io_error);
    EXPECT_NE(text.error().message.find("text.exr"), std::string::npos)
        << text.error().message;

    auto dir = read_exr(m_dir);
    EXPECT_FALSE(dir);

    const fs::path good = m_dir / "good.exr";
    ASSERT_TRUE(write_exr(good, random_image(64, 32, 9), {}, {}));
    const std::string bytes = slurp(good);
    ASSERT_GT(bytes.size(), 1000u);
    for (std::size_t length : {std::size_t{0}, std::size_t{4}, std::size_t{8},
                               std::size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
        dump(m_dir / "cut.exr", bytes.substr(0, length));
        auto cut = read_exr(m_dir / "cut.exr");
        EXPECT_FALSE(cut) << "truncated to " << length;
        if (!cut) {
            EXPECT_EQ(cut.error().code, ErrorCode::io_error);
        }
    }
    // Corrupted pixel data (the header is the first few hundred bytes): an error or
    // garbage pixels, but never a crash or an exception.
    std::mt19937 rng(4);
    for (int trial = 0; trial < 20; ++trial) {
        std::string corrupt = bytes;
        for (int k = 0; k < 8; ++k)
            corrupt[600 + rng() % (corrupt.size() - 600)] = static_cast<char>(rng());
        dump(m_dir / "corrupt.exr", corrupt);
        auto result = read_exr(m_dir / "corrupt.exr");
        if (!result) {
            EXPECT_EQ(result.error().code, ErrorCode::io_error);
        }
    }
}

// Parses a PNG written by write_png_preview: checks chunk CRCs, returns the inflated
// scanlines (with their filter bytes) and the size.
std::string inflate_png(const std::string& png, std::uint32_t* width,
                        std::uint32_t* height) {
    auto u32 = [&](std::size_t at) {
        return (std::uint32_t(std::uint8_t(png[at])) << 24) |
               (std::uint32_t(std::uint8_t(png[at + 1])) << 16) |
               (std::uint32_t(std::uint8_t(png[at + 2])) << 8) |
               std::uint32_t(std::uint8_t(png[at + 3]));
    };
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    std::string idat;
    for (std::size_t at = 8; at + 12 <= png.size();) {
        const std::uint32_t length = u32(at);
        const std::string type = png.substr(at + 4, 4);
        const auto* start = reinterpret_cast<const Bytef*>(png.data() + at + 4);
        EXPECT_EQ(crc32(0, start, length + 4), u32(at + 8 + length)) << type;
        if (type == "IHDR") {
            *width = u32(at + 8);
            *height = u32(at + 12);
            EXPECT_EQ(png[at + 16], 8); // bit depth
            EXPECT_EQ(png[at + 17], 2); // RGB
        } else if (type == "IDAT") {
            idat += png.substr(at + 8, length);
        }
        at += 12 + length;
    }
    std::string raw(std::size_t(*height) * (1 + 3 * std::size_t(*width)), '\0');
    uLongf size = static_cast<uLongf>(raw.size());
    EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &size,
                         reinterpret_cast<const Bytef*>(idat.data()),
                         static_cast<uLong>(idat.size())),
              Z_OK);
    EXPECT_EQ(size, raw.size());
    return raw;
}

TEST_F(ExrIo, PngPreviewIsSrgbEncoded) {
    Image image = Image::zeros(2, 2);
    image.rgb = {0.0f,  1.0f,          0.5f,  -1.0f, 2.0f,   0.0031308f,
                 0.25f, std::nanf(""), 0.18f, 1e30f, 0.001f, 0.2f};
    const fs::path path = m_dir / "preview.png";
    auto written = write_png_preview(path, image, 0);
    ASSERT_TRUE(written) << written.error().message;
    std::uint32_t w = 0, h = 0;
    std::string raw = inflate_png(slurp(path), &w, &h);
    ASSERT_EQ(w, 2u);
    ASSERT_EQ(h, 2u);
    auto px = [&](int y, int i) { return int(std::uint8_t(raw[y * 7 + 1 + i])); };
    EXPECT_EQ(raw[0], 0);
    EXPECT_EQ(raw[7], 0);     // filter bytes
    EXPECT_EQ(px(0, 0), 0);   // 0
    EXPECT_EQ(px(0, 1), 255); // 1
    EXPECT_EQ(px(0, 2), 188); // 0.5 -> 0.7354
    EXPECT_EQ(px(0, 3), 0);   // negative
    EXPECT_EQ(px(0, 4), 255); // clamped
    EXPECT_EQ(px(0, 5), 10);  // linear segment end: 0.04045 * 255
    EXPECT_EQ(px(1, 1), 0);   // NaN
    EXPECT_EQ(px(1, 3), 255); // huge
    EXPECT_EQ(px(1, 5), 124); // 0.2 -> 0.4844
    // Exposure +1 doubles the linear value: 0.25 -> 0.5 -> 188.
    ASSERT_TRUE(write_png_preview(path, image, 1));
    raw = inflate_png(slurp(path), &w, &h);
    EXPECT_EQ(px(1, 0), 188);
    EXPECT_EQ(listing(), std::vector<std::string>{"preview.png"});
    EXPECT_FALSE(write_png_preview(m_dir / "no" / "p.png", image, 0));
    EXPECT_FALSE(write_png_preview(path, Image{}, 0));
}

} // namespace
} // namespace caustics::image
