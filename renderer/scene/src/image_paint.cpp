#include "tessera/scene/image_paint.h"

#include "tessera/scene/working_pixel.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::scene {
namespace {

/// Catmull-Rom weights for the four taps around a sample at fraction t of the way from tap 1
/// to tap 2 (Keys' cubic with a = −0.5).
void cubicWeights(float t, float w[4]) {
    const float t2 = t * t, t3 = t2 * t;
    w[0] = -0.5f * t3 + t2 - 0.5f * t;
    w[1] = 1.5f * t3 - 2.5f * t2 + 1.0f;
    w[2] = -1.5f * t3 + 2.0f * t2 + 0.5f * t;
    w[3] = 0.5f * t3 - 0.5f * t2;
}

/// Converts one decoded row (DecodedImage: components, then alpha when it has one) into
/// premultiplied working values (floats in the sample type's range) at `alpha`, `inks` + 1 per
/// texel.
void convertRow(const render::DecodedImage& decoded, uint32_t space, const float* src, float alpha,
                const render::ColorConverter& converter, bool complement, float max,
                std::vector<float>& components, std::vector<float>& inks, float* out) {
    const uint32_t width = decoded.width();
    const uint32_t n = decoded.components();
    const uint32_t stride = decoded.channels();
    const uint32_t outInks = converter.output().inks();
    inks.resize(size_t(width) * outInks);
    const float* colors = src;
    if (decoded.hasAlpha()) { // convertMany wants the components alone
        components.resize(size_t(width) * n);
        for (uint32_t x = 0; x < width; ++x)
            std::copy_n(src + size_t(x) * stride, n, &components[size_t(x) * n]);
        colors = components.data();
    }
    converter.convertMany(space, colors, width, inks.data());
    for (uint32_t x = 0; x < width; ++x) {
        const float own = decoded.hasAlpha() ? src[size_t(x) * stride + n] : 1.0f;
        const float a = alpha * std::clamp(own, 0.0f, 1.0f);
        float* o = out + size_t(x) * (outInks + 1);
        for (uint32_t c = 0; c < outInks; ++c) {
            const float v = std::clamp(inks[size_t(x) * outInks + c], 0.0f, 1.0f);
            o[c] = (complement ? 1.0f - v : v) * a * max;
        }
        o[outInks] = a * max;
    }
}

template <typename T> void storeSamples(const float* values, uint32_t count, uint8_t* out) {
    T* o = reinterpret_cast<T*>(out);
    for (uint32_t i = 0; i < count; ++i)
        o[i] = T(std::lround(values[i]));
}

} // namespace

Result<std::unique_ptr<ImagePaint>>
ImagePaint::build(const dl::DisplayList& list, const dl::Image& image,
                  const dl::Affine& imageToDevice, float alpha, const uint8_t* maskColor,
                  const render::ColorConverter& converter, render::PixelFormat format,
                  uint32_t pixelBytes) {
    if (!imageToDevice.isFinite() || imageToDevice.determinant() == 0.0f)
        return Status(ErrorCode::kInvalidArgument, "an image transform is degenerate");
    auto paint = std::make_unique<ImagePaint>();
    paint->mFormat = format;
    paint->mPixelBytes = pixelBytes;
    paint->mIsMask = image.isMask;
    // The decoded grid: the image's, or its soft mask's when that is finer.
    Result<render::DecodedImage> decoded = render::decodeImage(list, image, list.limits());
    if (!decoded) return decoded.status();
    const uint32_t gridWidth = decoded->width(), gridHeight = decoded->height();
    // Device pixels per grid pixel: the square root of one texel's area on the device.
    const double area =
        std::fabs(double(imageToDevice.determinant())) / (double(gridWidth) * double(gridHeight));
    const double scale = std::sqrt(area);
    uint32_t factor = 1;
    while (scale * factor < 0.5 && factor < 1u << 15 &&
           (gridWidth / (factor * 2) >= 1 || gridHeight / (factor * 2) >= 1))
        factor *= 2;
    const uint32_t width = (gridWidth + factor - 1) / factor;
    const uint32_t height = (gridHeight + factor - 1) / factor;
    paint->mWidth = width;
    paint->mHeight = height;
    // unit square → texel: column = x·width, row = (1 − y)·height (row 0 is the top, §8.3.24).
    const dl::Affine unitToTexel{float(width), 0, 0, -float(height), 0, float(height)};
    paint->mDeviceToTexel = imageToDevice.inverse().then(unitToTexel);
    // The filter follows the finest of the sampled images (the image or its soft mask), not the
    // combined grid, which only replicates their samples: device pixels per finest sample.
    const double fineScale =
        std::sqrt(std::fabs(double(imageToDevice.determinant())) /
                  (double(decoded->finestSourceWidth()) * double(decoded->finestSourceHeight())));
    const double texelScale = factor > 1 ? scale * factor : fineScale;
    if (texelScale >= 0.999)
        paint->mFilter = image.interpolate ? Filter::kBicubic : Filter::kNearest;
    else
        paint->mFilter = Filter::kBilinear;

    if (image.isMask) {
        paint->mSamples = 1;
        paint->mMaskColor.assign(maskColor, maskColor + pixelBytes);
        TESSERA_RETURN_IF_ERROR(paint->reduceMask(*decoded, factor));
    } else {
        TESSERA_RETURN_IF_ERROR(
            paint->reduceColor(*decoded, image.space, factor, alpha, converter));
    }
    return paint;
}

Status ImagePaint::reduceMask(render::DecodedImage& decoded, uint32_t factor) {
    // Coverage after the mask's Decode (1 = paint), box-averaged per texel.
    const uint32_t width = mWidth, height = mHeight;
    mTexels.assign(size_t(width) * height, 0);
    std::vector<float> row(decoded.width()), sums(width);
    for (uint32_t ty = 0; ty < height; ++ty) {
        std::fill(sums.begin(), sums.end(), 0.0f);
        const uint32_t y0 = ty * factor, y1 = std::min(decoded.height(), y0 + factor);
        for (uint32_t y = y0; y < y1; ++y) {
            TESSERA_RETURN_IF_ERROR(decoded.readRows(y, 1, row.data()));
            for (uint32_t x = 0; x < decoded.width(); ++x)
                sums[x / factor] += std::clamp(row[x], 0.0f, 1.0f);
        }
        for (uint32_t tx = 0; tx < width; ++tx) {
            const uint32_t x0 = tx * factor, x1 = std::min(decoded.width(), x0 + factor);
            const float mean = sums[tx] / float((x1 - x0) * (y1 - y0));
            mTexels[size_t(ty) * width + tx] = uint8_t(std::lround(mean * 255.0f));
        }
    }
    return Status::ok();
}

Status ImagePaint::reduceColor(render::DecodedImage& decoded, uint32_t space, uint32_t factor,
                               float alpha, const render::ColorConverter& converter) {
    const uint32_t width = mWidth, height = mHeight, pixelBytes = mPixelBytes;
    const bool wide = mFormat == render::PixelFormat::kNChannel16;
    const uint32_t channels = converter.output().inks() + 1;
    mSamples = channels;
    const float max = wide ? 65535.0f : 255.0f;
    const bool complement = render::isNChannel(mFormat);
    mTexels.assign(size_t(width) * height * pixelBytes, 0);
    std::vector<float> source(size_t(decoded.width()) * decoded.channels()), components, converted,
        row(size_t(decoded.width()) * channels), sums(size_t(width) * channels);
    for (uint32_t ty = 0; ty < height; ++ty) {
        std::fill(sums.begin(), sums.end(), 0.0f);
        const uint32_t y0 = ty * factor, y1 = std::min(decoded.height(), y0 + factor);
        for (uint32_t y = y0; y < y1; ++y) {
            TESSERA_RETURN_IF_ERROR(decoded.readRows(y, 1, source.data()));
            convertRow(decoded, space, source.data(), std::clamp(alpha, 0.0f, 1.0f), converter,
                       complement, max, components, converted, row.data());
            for (uint32_t x = 0; x < decoded.width(); ++x)
                for (uint32_t c = 0; c < channels; ++c)
                    sums[size_t(x / factor) * channels + c] += row[size_t(x) * channels + c];
        }
        for (uint32_t tx = 0; tx < width; ++tx) {
            const uint32_t x0 = tx * factor, x1 = std::min(decoded.width(), x0 + factor);
            const float inv = 1.0f / float((x1 - x0) * (y1 - y0));
            float* texel = &sums[size_t(tx) * channels];
            for (uint32_t c = 0; c < channels; ++c)
                texel[c] *= inv;
            uint8_t* out = mTexels.data() + (size_t(ty) * width + tx) * pixelBytes;
            if (wide)
                storeSamples<uint16_t>(texel, channels, out);
            else
                storeSamples<uint8_t>(texel, channels, out);
        }
    }
    return Status::ok();
}

template <typename T>
void ImagePaint::shadeRowAs(float x, float y, uint32_t count, uint8_t* out) const {
    const uint32_t n = mIsMask ? mPixelBytes / sizeof(T) : mSamples;
    const float max = float(render::SampleTraits<T>::kMax);
    // A pixel centre that falls on a texel boundary (a magnification by 3.75 puts every fourth
    // one there) takes, in nearest sampling, the texel below and to the right of it in device
    // space, as exact arithmetic does for an upright image (each texel a half-open interval),
    // rather than whichever side float rounding picks: the centre moves by kNearestTieNudge
    // device pixels, and each sample is computed from the row's start, so that no error
    // accumulates along the row. The GPU's paint.frag nudges by the same amount.
    constexpr float kNearestTieNudge = 1.0f / 256;
    const float nudge = mFilter == Filter::kNearest ? kNearestTieNudge : 0.0f;
    const dl::Point start = mDeviceToTexel.apply({x + 0.5f + nudge, y + 0.5f + nudge});
    const dl::Point step = mDeviceToTexel.applyLinear({1, 0});
    const T* texels = reinterpret_cast<const T*>(mTexels.data());
    const T* maskColor = reinterpret_cast<const T*>(mMaskColor.data());
    const int32_t w = int32_t(mWidth), h = int32_t(mHeight);
    auto clampX = [w](int32_t i) { return std::clamp(i, 0, w - 1); };
    auto clampY = [h](int32_t j) { return std::clamp(j, 0, h - 1); };
    if (mFilter == Filter::kNearest && !mIsMask) {
        // A nearest sample is its texel: stored premultiplied and valid, each sample already
        // what the weighted sum below would round back to.
        for (uint32_t i = 0; i < count; ++i) {
            const float tx = start.x + float(i) * step.x, ty = start.y + float(i) * step.y;
            const T* t = texels + (size_t(clampY(int32_t(std::floor(ty)))) * mWidth +
                                   clampX(int32_t(std::floor(tx)))) *
                                      n;
            std::memcpy(out + size_t(i) * n * sizeof(T), t, n * sizeof(T));
        }
        return;
    }
    float acc[64];
    for (uint32_t i = 0; i < count; ++i) {
        const dl::Point p{start.x + float(i) * step.x, start.y + float(i) * step.y};
        T* dst = reinterpret_cast<T*>(out) + size_t(i) * n;
        const uint32_t taps = mIsMask ? 1 : n;
        std::fill_n(acc, taps, 0.0f);
        auto add = [&](int32_t tx, int32_t ty, float weight) {
            if (mIsMask) {
                acc[0] += weight * float(mTexels[size_t(clampY(ty)) * mWidth + clampX(tx)]);
                return;
            }
            const T* t = texels + (size_t(clampY(ty)) * mWidth + clampX(tx)) * n;
            for (uint32_t c = 0; c < n; ++c)
                acc[c] += weight * float(t[c]);
        };
        switch (mFilter) {
        case Filter::kNearest: add(int32_t(std::floor(p.x)), int32_t(std::floor(p.y)), 1.0f); break;
        case Filter::kBilinear: {
            const float fx = p.x - 0.5f, fy = p.y - 0.5f;
            const float x0 = std::floor(fx), y0 = std::floor(fy);
            const float ax = fx - x0, ay = fy - y0;
            const auto ix = int32_t(x0), iy = int32_t(y0);
            add(ix, iy, (1 - ax) * (1 - ay));
            add(ix + 1, iy, ax * (1 - ay));
            add(ix, iy + 1, (1 - ax) * ay);
            add(ix + 1, iy + 1, ax * ay);
            break;
        }
        case Filter::kBicubic: {
            const float fx = p.x - 0.5f, fy = p.y - 0.5f;
            const float x0 = std::floor(fx), y0 = std::floor(fy);
            float wx[4], wy[4];
            cubicWeights(fx - x0, wx);
            cubicWeights(fy - y0, wy);
            const auto ix = int32_t(x0), iy = int32_t(y0);
            for (int32_t j = 0; j < 4; ++j)
                for (int32_t k = 0; k < 4; ++k)
                    add(ix - 1 + k, iy - 1 + j, wx[k] * wy[j]);
            break;
        }
        }
        if (mIsMask) {
            const float m = std::clamp(acc[0] / 255.0f, 0.0f, 1.0f);
            for (uint32_t c = 0; c < n; ++c)
                dst[c] = T(std::lround(float(maskColor[c]) * m));
            continue;
        }
        // Bicubic overshoots: keep the result valid premultiplied (each sample <= alpha).
        const float alpha = std::clamp(acc[n - 1], 0.0f, max);
        dst[n - 1] = T(std::lround(alpha));
        for (uint32_t c = 0; c + 1 < n; ++c)
            dst[c] = T(std::lround(std::clamp(acc[c], 0.0f, alpha)));
    }
}

void ImagePaint::shadeRow(float x, float y, uint32_t count, uint8_t* out) const {
    if (mFormat == render::PixelFormat::kNChannel16)
        shadeRowAs<uint16_t>(x, y, count, out);
    else
        shadeRowAs<uint8_t>(x, y, count, out);
}

} // namespace tessera::scene
