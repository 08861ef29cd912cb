#include "tessera/render/color_manager.h"

#include <algorithm>
#include <cmath>

namespace tessera::render {

Result<RgbaImage> proofImage(const dl::DisplayList& list, const NChannelImage& image,
                             std::shared_ptr<const std::vector<uint8_t>> cmykProfile) {
    OutputSpace output;
    output.process = OutputSpace::Process::kCmyk;
    output.spots = image.spots();
    output.cmykProfile = std::move(cmykProfile);
    auto converter = ColorConverter::create(list, output);
    if (!converter) return converter.status();
    RgbaImage proof(image.width(), image.height());
    const uint32_t channels = image.channels();
    std::vector<float> inks(size_t(image.width()) * channels), rgba(size_t(image.width()) * 4);
    for (uint32_t y = 0; y < image.height(); ++y) {
        for (uint32_t x = 0; x < image.width(); ++x)
            for (uint32_t c = 0; c < channels; ++c)
                inks[size_t(x) * channels + c] = image.sample(x, y, c);
        (*converter)->proofToRgb(inks.data(), image.width(), rgba.data());
        uint8_t* row = proof.data() + size_t(y) * image.width() * 4;
        for (size_t i = 0; i < rgba.size(); ++i)
            row[i] = uint8_t(std::lround(std::clamp(rgba[i], 0.0f, 1.0f) * 255.0f));
    }
    return proof;
}

} // namespace tessera::render
