// SPDX-License-Identifier: Apache-2.0
// EXR write/read with OpenEXR 3.1 (scanline, FLOAT, ZIP) and a small zlib PNG writer.
#include "client/image/exr_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <set>
#include <system_error>

#include <zlib.h>

#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>

#include "common/util/output_files.h"

namespace caustics::image {
namespace {

namespace fs = std::filesystem;

// Largest image read_exr accepts (guards allocations driven by a corrupt header).
constexpr std::int64_t k_max_pixels = std::int64_t{1} << 28;

// Attributes OpenEXR defines or reserves; user attributes may not reuse them.
const std::set<std::string>& reserved_attributes() {
    static const std::set<std::string> names = {"channels",
                                                "compression",
                                                "dataWindow",
                                                "displayWindow",
                                                "lineOrder",
                                                "pixelAspectRatio",
                                                "screenWindowCenter",
                                                "screenWindowWidth",
                                                "tiles",
                                                "name",
                                                "type",
                                                "version",
                                                "chunkCount",
                                                "view",
                                                "maxSamplesPerPixel",
                                                "multiView"};
    return names;
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// Checks the size of an image against its pixel vector.
bool consistent(const Image& image) {
    if (image.width <= 0 || image.height <= 0)
        return false;
    const auto pixels = static_cast<std::uint64_t>(image.width) *
                        static_cast<std::uint64_t>(image.height);
    return pixels <= static_cast<std::uint64_t>(k_max_pixels) &&
           image.rgb.size() == pixels * 3;
}

void discard(const fs::path& tmp) {
    std::error_code ec;
    fs::remove(tmp, ec);
}

Result<void> check_target(const fs::path& path) {
    if (path.empty() || !path.has_filename())
        return fail(ErrorCode::invalid_argument,
                    "cannot write " + quoted(path) + ": not a file name");
    return {};
}

Imf::Slice slice_of(const float* pixels, int width, int height) {
    return Imf::Slice::Make(Imf::FLOAT, pixels, Imath::V2i(0, 0), width, height,
                            3 * sizeof(float), 3 * sizeof(float) * std::size_t(width));
}

} // namespace

Result<fs::path> stage_exr(const fs::path& path, const Image& rgb,
                           const std::vector<std::pair<std::string, const Image*>>& aovs,
                           const ExrAttributes& attributes) {
    CAUSTICS_TRY(check_target(path));
    const std::string where = "cannot write " + quoted(path) + ": ";
    if (!consistent(rgb))
        return fail(ErrorCode::invalid_argument,
                    where + "bad image size " + std::to_string(rgb.width) + "x" +
                        std::to_string(rgb.height) + " with " +
                        std::to_string(rgb.rgb.size()) + " floats");
    std::set<std::string> layers;
    for (const auto& [name, image] : aovs) {
        if (name.empty() || name.find('.') != std::string::npos ||
            !layers.insert(name).second)
            return fail(ErrorCode::invalid_argument,
                        where + "bad or repeated AOV name '" + name + "'");
        if (image == nullptr || !consistent(*image) || image->width != rgb.width ||
            image->height != rgb.height)
            return fail(ErrorCode::invalid_argument,
                        where + "AOV '" + name + "' does not match the image size");
    }
    std::set<std::string> names;
    auto check_name = [&](const std::string& name) -> Result<void> {
        if (name.empty() || reserved_attributes().contains(name) ||
            !names.insert(name).second)
            return fail(ErrorCode::invalid_argument,
                        where + "bad, reserved or repeated attribute name '" + name +
                            "'");
        return {};
    };
    for (const auto& entry : attributes.strings)
        CAUSTICS_TRY(check_name(entry.first));
    for (const auto& entry : attributes.numbers)
        CAUSTICS_TRY(check_name(entry.first));

    const fs::path tmp = temp_path_next_to(path);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
        return fail(ErrorCode::io_error,
                    where + "cannot create " + quoted(tmp) + ": " + std::strerror(errno));
    try {
        Imf::Header header(rgb.width, rgb.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::FrameBuffer frame;
        const char* const components[3] = {"R", "G", "B"};
        auto add = [&](const std::string& prefix, const Image& image) {
            for (int c = 0; c < 3; ++c) {
                const std::string name = prefix + components[c];
                header.channels().insert(name, Imf::Channel(Imf::FLOAT));
                frame.insert(name,
                             slice_of(image.rgb.data() + c, image.width, image.height));
            }
        };
        add("", rgb);
        for (const auto& [name, image] : aovs)
            add(name + ".", *image);
        for (const auto& [name, value] : attributes.strings)
            header.insert(name, Imf::StringAttribute(value));
        for (const auto& [name, value] : attributes.numbers)
            header.insert(name, Imf::DoubleAttribute(value));
        {
            Imf::StdOFStream stream(out, tmp.c_str());
            Imf::OutputFile file(stream, header, 1);
            file.setFrameBuffer(frame);
            file.writePixels(rgb.height);
        } // the destructor writes the line offset table (and swallows its errors)
        out.close();
        if (!out) {
            discard(tmp);
            return fail(ErrorCode::io_error,
                        where + "write failed: " + std::strerror(errno));
        }
    } catch (const std::exception& e) {
        out.close();
        discard(tmp);
        return fail(ErrorCode::io_error, where + e.what());
    } catch (...) {
        out.close();
        discard(tmp);
        return fail(ErrorCode::io_error, where + "unknown OpenEXR error");
    }
    return tmp;
}

Result<void> write_exr(const fs::path& path, const Image& rgb,
                       const std::vector<std::pair<std::string, const Image*>>& aovs,
                       const ExrAttributes& attributes) {
    CAUSTICS_TRY_ASSIGN(const fs::path tmp, stage_exr(path, rgb, aovs, attributes));
    return replace_file(tmp, path);
}

Result<ExrImage> read_exr(const fs::path& path) {
    const std::string where = "cannot read " + quoted(path) + ": ";
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)  // a symlink loop, EACCES, ...
        return fail(ErrorCode::io_error, where + ec.message());
    if (!fs::exists(status))
        return fail(ErrorCode::not_found, where + "no such file");
    if (fs::is_directory(status))
        return fail(ErrorCode::io_error, where + "it is a folder");
    try {
        Imf::InputFile file(path.c_str(), 1);
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        const std::int64_t w = std::int64_t{window.max.x} - window.min.x + 1;
        const std::int64_t h = std::int64_t{window.max.y} - window.min.y + 1;
        if (w <= 0 || h <= 0 || w * h > k_max_pixels)
            return fail(ErrorCode::io_error, where + "unsupported data window " +
                                                 std::to_string(w) + "x" +
                                                 std::to_string(h));
        const int width = static_cast<int>(w), height = static_cast<int>(h);

        // Group the channels: R/G/B of the image and <layer>.R/G/B of each AOV.
        std::map<std::string, Image> layers; // "" = the RGB image
        Imf::FrameBuffer frame;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            const std::string name = it.name();
            const std::size_t dot = name.rfind('.');
            const std::string layer = dot == std::string::npos ? "" : name.substr(0, dot);
            const std::string component =
                dot == std::string::npos ? name : name.substr(dot + 1);
            int c = component == "R"   ? 0
                    : component == "G" ? 1
                    : component == "B" ? 2
                                       : -1;
            if (c < 0 || (dot != std::string::npos && layer.empty()))
                continue; // alpha, depth, ...: not ours
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
                return fail(ErrorCode::io_error,
                            where + "subsampled channel '" + name + "' is not supported");
            auto [pos, inserted] = layers.try_emplace(layer);
            if (inserted)
                pos->second = Image::zeros(width, height);
            frame.insert(name, Imf::Slice::Make(Imf::FLOAT, pos->second.rgb.data() + c,
                                                window, 3 * sizeof(float),
                                                3 * sizeof(float) * std::size_t(width)));
        }
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);

        ExrImage out;
        auto base = layers.find("");
        out.rgb =
            base != layers.end() ? std::move(base->second) : Image::zeros(width, height);
        for (auto& [name, image] : layers)
            if (!name.empty())
                out.aovs.emplace_back(name, std::move(image));
        for (auto it = header.begin(); it != header.end(); ++it) {
            if (const auto* s =
                    dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
                out.attributes.strings.emplace_back(it.name(), s->value());
            else if (const auto* d =
                         dynamic_cast<const Imf::DoubleAttribute*>(&it.attribute()))
                out.attributes.numbers.emplace_back(it.name(), d->value());
        }
        return out;
    } catch (const std::exception& e) {
        return fail(ErrorCode::io_error, where + e.what());
    } catch (...) {
        return fail(ErrorCode::io_error, where + "unknown OpenEXR error");
    }
}

namespace {

void put_u32(std::string* out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8)
        out->push_back(static_cast<char>((v >> shift) & 0xff));
}

// Appends a PNG chunk: length, type, data, CRC-32 over type and data.
void put_chunk(std::string* out, const char type[4], const std::string& data) {
    put_u32(out, static_cast<std::uint32_t>(data.size()));
    const std::size_t start = out->size();
    out->append(type, 4);
    out->append(data);
    const auto* bytes = reinterpret_cast<const Bytef*>(out->data() + start);
    put_u32(out, static_cast<std::uint32_t>(
                     crc32(0, bytes, static_cast<uInt>(out->size() - start))));
}

std::uint8_t to_srgb8(float linear, double scale) {
    double v = static_cast<double>(linear) * scale;
    if (!(v > 0))
        return 0; // also NaN
    v = std::min(v, 1.0);
    v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    return static_cast<std::uint8_t>(std::clamp(v * 255 + 0.5, 0.0, 255.0));
}

} // namespace

Result<fs::path> stage_png_preview(const fs::path& path, const Image& image,
                                   double exposure) {
    CAUSTICS_TRY(check_target(path));
    const std::string where = "cannot write " + quoted(path) + ": ";
    if (!consistent(image))
        return fail(ErrorCode::invalid_argument, where + "bad image size");
    const double scale = std::exp2(exposure);
    const auto w = static_cast<std::size_t>(image.width);
    const auto h = static_cast<std::size_t>(image.height);
    // Raw scanlines, each with filter type 0 (none).
    std::string raw;
    raw.reserve(h * (1 + 3 * w));
    for (std::size_t y = 0; y < h; ++y) {
        raw.push_back(0);
        for (std::size_t i = 0; i < 3 * w; ++i)
            raw.push_back(static_cast<char>(to_srgb8(image.rgb[y * 3 * w + i], scale)));
    }
    uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
    std::string packed(packed_size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                  reinterpret_cast<const Bytef*>(raw.data()),
                  static_cast<uLong>(raw.size()), 6) != Z_OK)
        return fail(ErrorCode::internal, where + "zlib compression failed");
    packed.resize(packed_size);

    std::string png("\x89PNG\r\n\x1a\n", 8);
    std::string ihdr;
    put_u32(&ihdr, static_cast<std::uint32_t>(w));
    put_u32(&ihdr, static_cast<std::uint32_t>(h));
    ihdr += std::string("\x08\x02\x00\x00\x00", 5); // 8 bit, RGB, deflate, no interlace
    put_chunk(&png, "IHDR", ihdr);
    put_chunk(&png, "sRGB", std::string(1, '\0')); // perceptual intent
    put_chunk(&png, "IDAT", packed);
    put_chunk(&png, "IEND", "");

    const fs::path tmp = temp_path_next_to(path);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
        return fail(ErrorCode::io_error,
                    where + "cannot create " + quoted(tmp) + ": " + std::strerror(errno));
    out.write(png.data(), static_cast<std::streamsize>(png.size()));
    out.close();
    if (!out) {
        discard(tmp);
        return fail(ErrorCode::io_error, where + "write failed: " + std::strerror(errno));
    }
    return tmp;
}

Result<void> write_png_preview(const fs::path& path, const Image& image,
                               double exposure) {
    CAUSTICS_TRY_ASSIGN(const fs::path tmp, stage_png_preview(path, image, exposure));
    return replace_file(tmp, path);
}

} // namespace caustics::image
