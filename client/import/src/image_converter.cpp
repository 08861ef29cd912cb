#include "image_converter.h"

#include "mupdf_calls.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::import {
namespace {

/// Owns one fz_pixmap reference. fz_drop_pixmap never throws, so this is safe in C++ frames.
class PixmapRef {
public:
    PixmapRef(fz_context* ctx, fz_pixmap* pixmap) : mCtx(ctx), mPixmap(pixmap) {}
    PixmapRef(const PixmapRef&) = delete;
    PixmapRef& operator=(const PixmapRef&) = delete;
    ~PixmapRef() { fz_drop_pixmap(mCtx, mPixmap); }
    fz_pixmap* get() const { return mPixmap; }
    void reset(fz_pixmap* pixmap) {
        fz_drop_pixmap(mCtx, mPixmap);
        mPixmap = pixmap;
    }

private:
    fz_context* mCtx;
    fz_pixmap* mPixmap;
};

/// A tightly packed copy of `channels` channels (starting at `first`) of each pixel.
struct Pixels {
    uint32_t width = 0, height = 0, channels = 0;
    std::vector<uint8_t> bytes;
};

Pixels copyChannels(fz_context* ctx, fz_pixmap* pix, int first, int channels) {
    Pixels out;
    out.width = static_cast<uint32_t>(fz_pixmap_width(ctx, pix));
    out.height = static_cast<uint32_t>(fz_pixmap_height(ctx, pix));
    out.channels = static_cast<uint32_t>(channels);
    const int n = fz_pixmap_components(ctx, pix);
    const auto stride = static_cast<size_t>(fz_pixmap_stride(ctx, pix));
    const unsigned char* samples = fz_pixmap_samples(ctx, pix);
    out.bytes.resize(size_t{out.width} * out.height * out.channels);
    uint8_t* dst = out.bytes.data();
    for (uint32_t y = 0; y < out.height; ++y) {
        const unsigned char* row = samples + y * stride;
        for (uint32_t x = 0; x < out.width; ++x, dst += channels)
            std::memcpy(dst, row + size_t{x} * n + first, static_cast<size_t>(channels));
    }
    return out;
}

/// Box-filters by an integer factor (on premultiplied data, where averaging is correct).
Pixels reduceBy(const Pixels& in, uint32_t factor) {
    Pixels out;
    out.channels = in.channels;
    out.width = (in.width + factor - 1) / factor;
    out.height = (in.height + factor - 1) / factor;
    out.bytes.resize(size_t{out.width} * out.height * out.channels);
    std::vector<uint32_t> sum(out.channels);
    for (uint32_t oy = 0; oy < out.height; ++oy) {
        for (uint32_t ox = 0; ox < out.width; ++ox) {
            std::fill(sum.begin(), sum.end(), 0u);
            const uint32_t y1 = std::min(in.height, (oy + 1) * factor);
            const uint32_t x1 = std::min(in.width, (ox + 1) * factor);
            for (uint32_t y = oy * factor; y < y1; ++y)
                for (uint32_t x = ox * factor; x < x1; ++x)
                    for (uint32_t c = 0; c < in.channels; ++c)
                        sum[c] += in.bytes[(size_t{y} * in.width + x) * in.channels + c];
            const uint32_t count = (y1 - oy * factor) * (x1 - ox * factor);
            for (uint32_t c = 0; c < out.channels; ++c)
                out.bytes[(size_t{oy} * out.width + ox) * out.channels + c] =
                    static_cast<uint8_t>((sum[c] + count / 2) / count);
        }
    }
    return out;
}

/// MuPDF pixmaps are premultiplied; the display list wants straight alpha (dl::Image).
void unpremultiply(Pixels& p) {
    const uint32_t color = p.channels - 1;
    for (size_t i = 0; i < p.bytes.size(); i += p.channels) {
        const uint32_t a = p.bytes[i + color];
        if (a == 255) continue;
        for (uint32_t c = 0; c < color; ++c)
            p.bytes[i + c] = a == 0 ? 0 : static_cast<uint8_t>(
                                              std::min(255u, (p.bytes[i + c] * 255u + a / 2) / a));
    }
}

} // namespace

ImageConverter::ImageConverter(fz_context* ctx, ColorMapper& colors, Warnings& warnings,
                               const dl::Limits& limits)
    : mCtx(ctx), mColors(colors), mWarnings(warnings), mLimits(limits),
      mBytesLeft(limits.maxImageBytes) {}

int ImageConverter::reduction(const fz_image* image) const {
    const uint32_t cap = std::max(1u, std::min(kMaxImportDimension, mLimits.maxImageDimension));
    const auto w = static_cast<uint64_t>(std::max(image->w, 1));
    const auto h = static_cast<uint64_t>(std::max(image->h, 1));
    const uint64_t bytesPerPixel = static_cast<uint64_t>(image->n) + 1;
    uint64_t r = std::max((w + cap - 1) / cap, (h + cap - 1) / cap);
    const auto fits = [&](uint64_t f) {
        const uint64_t pixels = ((w + f - 1) / f) * ((h + f - 1) / f);
        return pixels <= mLimits.maxImagePixels && pixels * bytesPerPixel <= mBytesLeft;
    };
    while (!fits(r) && r < w + h) r *= 2;
    return static_cast<int>(std::min<uint64_t>(r, 1u << 20));
}

fz_pixmap* ImageConverter::decode(fz_image* image) {
    const int r = reduction(image);
    if (r > 1) mWarnings.add("image reduced");
    fz_pixmap* pix = imagePixmapNoThrow(mCtx, image, r);
    if (!pix) mWarnings.add("undecodable image");
    return pix;
}

fz_pixmap* ImageConverter::toMappedSpace(fz_pixmap* pix, uint32_t& space) {
    fz_colorspace* cs = fz_pixmap_colorspace(mCtx, pix);
    const ColorMapping m = mColors.mapping(cs);
    space = m.space;
    const bool exact = m.route == ColorMapping::Route::kCopy && cs &&
                       fz_pixmap_colorants(mCtx, pix) == static_cast<int>(m.components) &&
                       fz_pixmap_spots(mCtx, pix) == 0;
    if (exact) return fz_keep_pixmap(mCtx, pix);
    fz_colorspace* target = m.route == ColorMapping::Route::kConvert ? m.target : nullptr;
    if (!target || m.route == ColorMapping::Route::kIndexed) target = fz_device_rgb(mCtx);
    if (target == fz_device_rgb(mCtx)) space = dl::kDeviceRGB;
    if (!m.warning.empty()) mWarnings.add(m.warning);
    fz_pixmap* out = convertPixmapNoThrow(mCtx, pix, target);
    if (!out) mWarnings.add("unconvertible image");
    return out;
}

std::optional<dl::Image> ImageConverter::color(fz_image* image) {
    PixmapRef decoded(mCtx, decode(image));
    if (!decoded.get()) return std::nullopt;
    uint32_t space = dl::kDeviceRGB;
    PixmapRef pix(mCtx, toMappedSpace(decoded.get(), space));
    if (!pix.get()) return std::nullopt;
    const int n = fz_pixmap_components(mCtx, pix.get());
    const bool alpha = fz_pixmap_alpha(mCtx, pix.get()) != 0;
    Pixels pixels = copyChannels(mCtx, pix.get(), 0, n);
    const uint32_t cap = std::min(kMaxImportDimension, mLimits.maxImageDimension);
    if (pixels.width > cap || pixels.height > cap)
        pixels = reduceBy(pixels, (std::max(pixels.width, pixels.height) + cap - 1) / cap);
    if (alpha) unpremultiply(pixels);
    dl::Image out;
    out.width = pixels.width;
    out.height = pixels.height;
    out.space = space;
    out.hasAlpha = alpha;
    out.pixels = std::move(pixels.bytes);
    return finish(std::move(out), image);
}

std::optional<dl::Image> ImageConverter::coverage(fz_image* image, bool asGray) {
    PixmapRef pix(mCtx, decode(image));
    if (!pix.get()) return std::nullopt;
    int n = fz_pixmap_components(mCtx, pix.get());
    if (n != 1 && !fz_pixmap_alpha(mCtx, pix.get())) {
        // A soft mask that decoded with color: its gray value is the coverage (PDF §11.6.5.2).
        pix.reset(convertPixmapNoThrow(mCtx, pix.get(), fz_device_gray(mCtx)));
        if (!pix.get()) return std::nullopt;
        n = fz_pixmap_components(mCtx, pix.get());
    }
    // One channel (a stencil decodes as a bare alpha plane), or the alpha channel, which is last.
    Pixels pixels = copyChannels(mCtx, pix.get(), n - 1, 1);
    const uint32_t cap = std::min(kMaxImportDimension, mLimits.maxImageDimension);
    if (pixels.width > cap || pixels.height > cap)
        pixels = reduceBy(pixels, (std::max(pixels.width, pixels.height) + cap - 1) / cap);
    dl::Image out;
    out.width = pixels.width;
    out.height = pixels.height;
    out.space = dl::kDeviceGray;
    out.isMask = !asGray;
    out.pixels = std::move(pixels.bytes);
    return finish(std::move(out), image);
}

std::optional<dl::Image> ImageConverter::finish(dl::Image image, fz_image* source) {
    if (image.width == 0 || image.height == 0) return std::nullopt;
    if (image.pixels.size() > mBytesLeft) {
        mWarnings.add("image over byte limit");
        return std::nullopt;
    }
    mBytesLeft -= image.pixels.size();
    image.interpolate = source->interpolate != 0;
    return image;
}

} // namespace tessera::import
