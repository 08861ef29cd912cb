// <image>: the reference's bytes (svg_image.h), then either an encoded raster image in the
// display list (PNG, JPEG; the renderer decodes them) or a nested SVG document drawn into the
// image's viewport by a converter that writes into the same display list.
#include "svg_image.h"

#include "svg_converter.h"
#include "svg_css.h"
#include "svg_geometry.h"
#include "svg_parse.h"
#include "svg_raster.h"
#include "tessera/dl/image_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

namespace tessera::import::svg {
namespace {

int base64Value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
}

std::optional<std::vector<uint8_t>> decodeBase64(std::string_view text) {
    std::vector<uint8_t> out;
    out.reserve(text.size() * 3 / 4);
    uint32_t buffer = 0;
    int bits = 0;
    for (const char c : text) {
        if (c == '=') break;
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
        const int v = base64Value(c);
        if (v < 0) return std::nullopt;
        buffer = (buffer << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(uint8_t(buffer >> bits));
        }
    }
    return out;
}

std::vector<uint8_t> decodePercent(std::string_view text) {
    std::vector<uint8_t> out;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '%' && i + 2 < text.size()) {
            const auto hex = [](char c) {
                return c >= '0' && c <= '9'                 ? c - '0'
                       : (c | 32) >= 'a' && (c | 32) <= 'f' ? (c | 32) - 'a' + 10
                                                            : -1;
            };
            const int hi = hex(text[i + 1]), lo = hex(text[i + 2]);
            if (hi >= 0 && lo >= 0) {
                out.push_back(uint8_t(hi * 16 + lo));
                i += 2;
                continue;
            }
        }
        out.push_back(uint8_t(text[i]));
    }
    return out;
}

/// The clip that keeps a raster image inside its viewport (SVG 2 §12.3, overflow hidden), or
/// none when the fitted image lies inside it. An image edge that meets the viewport's edge must
/// not be clipped there too: both would cover the edge pixel by area, and the two coverages
/// would multiply (a quarter-covered pixel drawn at a sixteenth). So the clip keeps the
/// viewport's edge only on the sides where the image crosses it (slice), and lies well outside
/// the image on the others.
std::optional<dl::Rect> imageClip(const dl::Rect& image, const dl::Rect& viewport) {
    const float eps = 1e-5f * std::max({std::abs(image.x0), std::abs(image.x1), std::abs(image.y0),
                                        std::abs(image.y1), 1.0f});
    const float mx = image.width(), my = image.height();
    const bool left = image.x0<viewport.x0 - eps, right = image.x1> viewport.x1 + eps;
    const bool top = image.y0<viewport.y0 - eps, bottom = image.y1> viewport.y1 + eps;
    if (!(left || right || top || bottom)) return std::nullopt;
    return dl::Rect{left ? viewport.x0 : image.x0 - mx, top ? viewport.y0 : image.y0 - my,
                    right ? viewport.x1 : image.x1 + mx, bottom ? viewport.y1 : image.y1 + my};
}

} // namespace

Result<ImageData> loadImageData(std::string_view href, const std::string& baseDirectory,
                                uint64_t maxBytes) {
    href = trim(href);
    ImageData data;
    if (href.starts_with("data:")) {
        const size_t comma = href.find(',');
        if (comma == std::string_view::npos)
            return Status(ErrorCode::kInvalidArgument, "a data URL without a comma");
        const std::string_view header = href.substr(5, comma - 5);
        const std::string_view payload = href.substr(comma + 1);
        data.mediaType = std::string(header.substr(0, std::min(header.find(';'), header.size())));
        if (header.find(";base64") != std::string_view::npos) {
            auto bytes = decodeBase64(payload);
            if (!bytes) return Status(ErrorCode::kInvalidArgument, "bad base64 in a data URL");
            data.bytes = std::move(*bytes);
        } else {
            data.bytes = decodePercent(payload);
        }
    } else {
        if (href.find("://") != std::string_view::npos)
            return Status(ErrorCode::kUnsupported, "remote image URLs are never fetched");
        if (baseDirectory.empty())
            return Status(ErrorCode::kUnsupported,
                          "file references need a document read from a file");
        std::string path(href.starts_with("file://") ? href.substr(7) : href);
        if (!path.empty() && path.front() != '/')
            path = baseDirectory + "/" + path;
        else
            return Status(ErrorCode::kUnsupported, "absolute image paths are not read");
        data.directory = path.substr(0, path.find_last_of('/'));
        std::FILE* file = std::fopen(path.c_str(), "rb");
        if (!file) return Status(ErrorCode::kIo, "cannot open image " + path);
        uint8_t chunk[65536];
        size_t n;
        while ((n = std::fread(chunk, 1, sizeof(chunk), file)) > 0) {
            data.bytes.insert(data.bytes.end(), chunk, chunk + n);
            if (data.bytes.size() > maxBytes) break;
        }
        std::fclose(file);
    }
    if (data.bytes.size() > maxBytes)
        return Status(ErrorCode::kLimitExceeded,
                      "image over the limit maxFileBytes = " + std::to_string(maxBytes));
    return data;
}

ImageKind sniffImage(const std::vector<uint8_t>& b) {
    const auto starts = [&](const char* sig, size_t n) {
        return b.size() >= n && std::memcmp(b.data(), sig, n) == 0;
    };
    if (starts("\x89PNG", 4)) return ImageKind::kPng;
    if (starts("\xff\xd8\xff", 3)) return ImageKind::kJpeg;
    if (starts("GIF8", 4)) return ImageKind::kGif;
    if (b.size() >= 12 && starts("RIFF", 4) && std::memcmp(b.data() + 8, "WEBP", 4) == 0)
        return ImageKind::kWebp;
    if (starts("\x1f\x8b", 2)) return ImageKind::kSvgz;
    const std::string_view text(reinterpret_cast<const char*>(b.data()),
                                std::min<size_t>(b.size(), 4096));
    if (text.find("<svg") != std::string_view::npos) return ImageKind::kSvg;
    return ImageKind::kUnknown;
}

dl::Rect SvgConverter::imageViewportRect(const Element& e, const Frame& frame) const {
    const double x = length(e, "x", Axis::kX, frame, 0), y = length(e, "y", Axis::kY, frame, 0);
    const double w = length(e, "width", Axis::kX, frame, 0),
                 h = length(e, "height", Axis::kY, frame, 0);
    return {float(x), float(y), float(x + w), float(y + h)};
}

void SvgConverter::renderImage(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    if (!frame.style.visible || !countDrawn()) return;
    const std::string* href = e.attribute("href");
    if (!href) return;
    auto data = loadImageData(*href, mDoc.baseDirectory, mSvgLimits.maxFileBytes);
    if (!data) {
        mWarnings.add("svg image: " + data.status().message());
        return;
    }
    const ImageKind kind = sniffImage(data->bytes);
    // The intrinsic size: the raster's pixels, or the nested document's page.
    double iw = 0, ih = 0;
    std::optional<Document> nested;
    dl::Image image;
    if (kind == ImageKind::kPng || kind == ImageKind::kJpeg) {
        const dl::ImageEncoding encoding =
            kind == ImageKind::kPng ? dl::ImageEncoding::kPng : dl::ImageEncoding::kJpeg;
        const auto header = dl::readEncodedImageHeader(encoding, data->bytes);
        if (!header) {
            mWarnings.add("svg image: " + header.status().message());
            return;
        }
        image.width = header->width;
        image.height = header->height;
        image.space = header->colorComponents == 1   ? dl::kDeviceGray
                      : header->colorComponents == 4 ? dl::kDeviceCMYK
                                                     : dl::kDeviceRGB;
        image.hasAlpha = header->hasAlpha;
        image.encoding = encoding;
        image.interpolate = frame.style.smoothImages;
        image.pixels = std::move(data->bytes);
        iw = header->width;
        ih = header->height;
    } else if (kind == ImageKind::kSvg || kind == ImageKind::kSvgz) {
        if (mNestingLevel >= 4) {
            mWarnings.add("svg image: SVG images nested over 4 deep");
            return;
        }
        auto parsed = parseDocument(data->bytes, mSvgLimits);
        if (!parsed) {
            mWarnings.add("svg image: " + parsed.status().message());
            return;
        }
        nested = std::move(parsed.value());
        // A file's own references resolve against its directory; a document from a data: URL
        // reads no files at all, as resvg (structure/image/nested-external-png) and browsers.
        nested->baseDirectory = data->directory;
        applyCascade(*nested);
        const Viewport size = pageSize(*nested).value_or(Viewport{100, 100});
        iw = size.width;
        ih = size.height;
    } else if (kind == ImageKind::kGif || kind == ImageKind::kWebp) {
        auto decoded = decodeRaster(data->bytes, kind == ImageKind::kGif ? "gif" : "webp", mLimits);
        if (!decoded) {
            mWarnings.add("svg image: " + decoded.status().message());
            return;
        }
        image = std::move(decoded.value());
        image.interpolate = frame.style.smoothImages;
        iw = image.width;
        ih = image.height;
    } else {
        mWarnings.add("svg image: unknown format");
        return;
    }
    if (!(iw > 0 && ih > 0)) return;
    // SVG 2 §12.3: auto width/height take the intrinsic size, keeping its ratio.
    double x = length(e, "x", Axis::kX, frame, 0), y = length(e, "y", Axis::kY, frame, 0);
    double w = length(e, "width", Axis::kX, frame, -1),
           h = length(e, "height", Axis::kY, frame, -1);
    if (w < 0 && h < 0) {
        w = iw;
        h = ih;
    } else if (w < 0) {
        w = h * iw / ih;
    } else if (h < 0) {
        h = w * ih / iw;
    }
    if (!(w > 0 && h > 0) || !inFloatRange({x, y, x + w, y + h})) return;
    const std::string* par = e.attribute("preserveAspectRatio");
    const dl::Affine fit =
        fitViewBox({0, 0, float(iw), float(ih)}, {float(x), float(y), float(x + w), float(y + h)},
                   par ? *par : "");
    const dl::Rect viewport{float(x), float(y), float(x + w), float(y + h)};
    const std::optional<dl::Rect> clip =
        nested ? std::optional(viewport)
               : imageClip(fit.mapRect({0, 0, float(iw), float(ih)}), viewport);
    if (clip) {
        dl::PathBuilder path;
        path.rect(clip->x0, clip->y0, clip->width(), clip->height());
        mBuilder.pushClipPath(mBuilder.addPath(path), transformId(frame.ctm),
                              dl::FillRule::kNonZero);
    }
    if (nested) {
        SvgConverter inner(*nested, mSvgLimits, mLimits, mBuilder, mNestingLevel + 1);
        inner.renderDocument(fit.then(frame.ctm));
        for (const ImportWarning& w : inner.mWarnings.sorted())
            mWarnings.add(w.construct, w.count);
        if (!inner.mFailure.isOk()) fail(inner.mFailure);
    } else {
        // Image space is the unit square with row 0 at y = 1 (PDF §8.3.24).
        const dl::Affine unit{float(iw), 0, 0, float(-ih), 0, float(ih)};
        mBuilder.drawImage(mBuilder.addImage(std::move(image)),
                           transformId(unit.then(fit).then(frame.ctm)));
    }
    if (clip) mBuilder.popClip();
}

} // namespace tessera::import::svg
