// SPDX-License-Identifier: Apache-2.0
// EXR output and input for the render worker: RGB plus AOV layers and provenance
// attributes. The only files of the project that include OpenEXR (DESIGN.md §3).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/util/result.h"

namespace caustics::image {

// A float RGB image: row-major (row 0 at the top), 3 floats per pixel (R, G, B).
struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;

    // Returns an image of the given size filled with 0.
    static Image zeros(int width, int height) {
        return Image{width, height,
                     std::vector<float>(static_cast<std::size_t>(width) *
                                            static_cast<std::size_t>(height) * 3,
                                        0.0f)};
    }
    friend bool operator==(const Image&, const Image&) = default;
};

// Extra header attributes: string and double attributes by name (e.g. "scene_hash",
// "spp"). Names must be non-empty and must not be a standard EXR attribute
// ("channels", "compression", "dataWindow", ...).
struct ExrAttributes {
    std::vector<std::pair<std::string, std::string>> strings;
    std::vector<std::pair<std::string, double>> numbers;

    friend bool operator==(const ExrAttributes&, const ExrAttributes&) = default;
};

// What read_exr returns: the RGB image, each layer "name" with channels name.R/G/B, and
// the file's string and double attributes (other attribute types are skipped).
struct ExrImage {
    Image rgb;
    std::vector<std::pair<std::string, Image>> aovs; // sorted by name
    ExrAttributes attributes;                        // sorted by name
};

// Writes a scanline EXR with FLOAT channels R, G, B and <name>.R/G/B per AOV, ZIP
// compression and the attributes. Writes `path` + ".tmp-<pid>-<n>" in the same folder
// and renames it over `path` (replace_file, common/util/output_files.h: only a regular
// file is replaced), so a failure leaves no partial file (and keeps an older file at
// `path`). Fails with invalid_argument for bad sizes or names (every AOV must match the
// RGB size; names are non-empty, unique, without '.'), with io_error naming the path
// when writing or renaming fails. Never throws.
Result<void> write_exr(const std::filesystem::path& path, const Image& rgb,
                       const std::vector<std::pair<std::string, const Image*>>& aovs,
                       const ExrAttributes& attributes);

// write_exr without the rename: returns the finished temporary file next to `path`
// (for StagedFiles, which renames several outputs together). Same checks and errors.
Result<std::filesystem::path> stage_exr(
    const std::filesystem::path& path, const Image& rgb,
    const std::vector<std::pair<std::string, const Image*>>& aovs,
    const ExrAttributes& attributes);

// Reads an EXR written by write_exr or another tool (HALF/UINT channels are converted
// to float; a missing R, G or B reads as 0; layers need at least one of .R/.G/.B).
// Fails with not_found for a missing file and io_error (naming the path and OpenEXR's
// message) for an unreadable, non-EXR, truncated or oversized (> 2^28 pixels) file.
// Never throws.
Result<ExrImage> read_exr(const std::filesystem::path& path);

// Writes an 8-bit sRGB PNG preview: linear value * 2^exposure, clamped to [0, 1], then
// the sRGB transfer curve (NaN -> 0). Uses zlib; same temp-file-and-rename rule and
// errors as write_exr.
Result<void> write_png_preview(const std::filesystem::path& path, const Image& image,
                               double exposure = 0);
// write_png_preview without the rename: returns the finished temporary file.
Result<std::filesystem::path> stage_png_preview(const std::filesystem::path& path,
                                                const Image& image, double exposure = 0);

} // namespace caustics::image
