// SPDX-License-Identifier: Apache-2.0
// caustics-imgdiff: error of a test EXR against a reference EXR, for the accuracy-vs-time
// harness (tests/bench/accuracy_time.py). Prints one CSV line:
//   relmse,relmse_trimmed,mse,mean_test,mean_ref,values
// relMSE = mean over pixels and channels of (t - r)^2 / (r^2 + eps), eps = 1e-2 (the
// usual rendering metric; eps keeps dark pixels from dominating). relmse_trimmed drops the
// largest `--trim` fraction of the per-value terms first (default 1e-3: outlier rejection,
// reported beside the full value, never instead of it). ref_noise: when REF.exr has a
// "variance" layer (the renderer's variance of its mean, RGB), the mean of
// var_r / (r^2 + eps): the part of relMSE that is the reference's own noise, since
// E[(t - r)^2] = (t - E r)^2 + var_r for an independent reference (nan without the layer
// or with --layer).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "client/image/exr_io.h"

namespace {

using caustics::image::Image;

constexpr const char* k_usage = R"(usage: caustics-imgdiff TEST.exr REF.exr [options]

Prints relmse,relmse_trimmed,mse,mean_test,mean_ref,values,ref_noise (CSV, no header).

  --layer NAME    compare the AOV layer NAME (e.g. caustic) instead of RGB
  --trim F        fraction of largest relMSE terms dropped for relmse_trimmed (1e-3)
  --eps E         relMSE denominator offset (1e-2)
  --header        print the CSV header line first

caustics-imgdiff --attributes FILE.exr prints the file's string and number attributes as
name=value lines (render seconds, spp, mode, ... for the harness).
)";

int fail(const std::string& message) {
    std::fprintf(stderr, "caustics-imgdiff: %s\n", message.c_str());
    return 1;
}

const Image* pick(const caustics::image::ExrImage& exr, const std::string& layer) {
    if (layer.empty()) return &exr.rgb;
    for (const auto& [name, image] : exr.aovs)
        if (name == layer) return &image;
    return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::string(argv[1]) == "--attributes") {
        auto exr = caustics::image::read_exr(argv[2]);
        if (!exr) return fail(exr.error().message);
        for (const auto& [name, value] : exr->attributes.strings)
            std::printf("%s=%s\n", name.c_str(), value.c_str());
        for (const auto& [name, value] : exr->attributes.numbers)
            std::printf("%s=%.17g\n", name.c_str(), value);
        return 0;
    }
    std::vector<std::string> files;
    std::string layer;
    double trim = 1e-3, eps = 1e-2;
    bool header = false;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        const bool has_value = k + 1 < argc;
        if (arg == "--help" || arg == "-h") {
            std::fputs(k_usage, stdout);
            return 0;
        } else if (arg == "--layer" && has_value) {
            layer = argv[++k];
        } else if (arg == "--trim" && has_value) {
            trim = std::atof(argv[++k]);
        } else if (arg == "--eps" && has_value) {
            eps = std::atof(argv[++k]);
        } else if (arg == "--header") {
            header = true;
        } else if (!arg.empty() && arg[0] == '-') {
            return fail("unknown or incomplete option " + arg + "\n" + k_usage);
        } else {
            files.push_back(arg);
        }
    }
    if (files.size() != 2) return fail(std::string("need TEST.exr and REF.exr\n") + k_usage);
    if (!(trim >= 0 && trim < 1) || !(eps > 0)) return fail("--trim in [0, 1), --eps > 0");
    auto test = caustics::image::read_exr(files[0]);
    if (!test) return fail(test.error().message);
    auto ref = caustics::image::read_exr(files[1]);
    if (!ref) return fail(ref.error().message);
    const Image* t = pick(*test, layer);
    const Image* r = pick(*ref, layer);
    if (!t || !r) return fail("layer '" + layer + "' missing in one of the files");
    if (t->width != r->width || t->height != r->height)
        return fail("image sizes differ");
    const Image* ref_var = layer.empty() ? pick(*ref, "variance") : nullptr;
    if (ref_var && ref_var->rgb.size() != r->rgb.size()) ref_var = nullptr;
    double ref_noise = ref_var ? 0.0 : std::nan("");
    std::vector<double> terms(t->rgb.size());
    double mse = 0, mean_t = 0, mean_r = 0;
    for (std::size_t k = 0; k < terms.size(); ++k) {
        const double a = t->rgb[k], b = r->rgb[k], d = a - b;
        terms[k] = d * d / (b * b + eps);
        if (ref_var) ref_noise += ref_var->rgb[k] / (b * b + eps);
        mse += d * d;
        mean_t += a;
        mean_r += b;
    }
    const double n = static_cast<double>(terms.size());
    double relmse = 0;
    for (double v : terms) relmse += v;
    std::sort(terms.begin(), terms.end());
    const auto kept = terms.size() - static_cast<std::size_t>(trim * n);
    double trimmed = 0;
    for (std::size_t k = 0; k < kept; ++k) trimmed += terms[k];
    if (header) std::printf("relmse,relmse_trimmed,mse,mean_test,mean_ref,values,ref_noise\n");
    std::printf("%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%.6g\n", relmse / n,
                kept ? trimmed / static_cast<double>(kept) : 0.0, mse / n, mean_t / n,
                mean_r / n, terms.size(), ref_noise / n);
    return 0;
}
