#include "jpx_decoder.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <openjpeg.h>

namespace tessera::import {
namespace {

/// The most components an image decoded here may have: MuPDF's FZ_MAX_COLORS.
constexpr OPJ_UINT32 kMaxComponents = 32;

/// The bytes OpenJPEG reads, as its memory stream's user data.
struct Source {
    const uint8_t* data;
    size_t size;
    size_t at = 0;
};

OPJ_SIZE_T readSource(void* buffer, OPJ_SIZE_T bytes, void* user) {
    auto* s = static_cast<Source*>(user);
    if (s->at >= s->size) return static_cast<OPJ_SIZE_T>(-1); // the end, as OpenJPEG wants it
    const size_t n = std::min<size_t>(bytes, s->size - s->at);
    std::memcpy(buffer, s->data + s->at, n);
    s->at += n;
    return n;
}

OPJ_OFF_T skipSource(OPJ_OFF_T bytes, void* user) {
    auto* s = static_cast<Source*>(user);
    if (bytes < 0) return -1;
    const size_t n = std::min<size_t>(static_cast<size_t>(bytes), s->size - s->at);
    s->at += n;
    return static_cast<OPJ_OFF_T>(n);
}

OPJ_BOOL seekSource(OPJ_OFF_T to, void* user) {
    auto* s = static_cast<Source*>(user);
    if (to < 0 || static_cast<size_t>(to) > s->size) return OPJ_FALSE;
    s->at = static_cast<size_t>(to);
    return OPJ_TRUE;
}

/// OpenJPEG's last error message, kept for `why`.
void keepError(const char* message, void* user) {
    auto* last = static_cast<std::string*>(user);
    *last = message;
    while (!last->empty() && (last->back() == '\n' || last->back() == ' '))
        last->pop_back();
}
void ignoreMessage(const char*, void*) {}

struct CodecDeleter {
    void operator()(opj_codec_t* c) const { opj_destroy_codec(c); }
};
struct StreamDeleter {
    void operator()(opj_stream_t* s) const { opj_stream_destroy(s); }
};
struct ImageDeleter {
    void operator()(opj_image_t* i) const { opj_image_destroy(i); }
};

/// decodeJpxColor, which catches what this throws.
std::optional<JpxColor> decode(const uint8_t* data, size_t size, uint32_t channels,
                               uint64_t maxPixels, JpxSpace& space, std::string& why) {
    static constexpr uint8_t kJp2Signature[] = {0, 0, 0, 12, 'j', 'P', ' ', ' '};
    const bool jp2 =
        size >= sizeof kJp2Signature && std::memcmp(data, kJp2Signature, sizeof kJp2Signature) == 0;
    std::unique_ptr<opj_codec_t, CodecDeleter> codec(
        opj_create_decompress(jp2 ? OPJ_CODEC_JP2 : OPJ_CODEC_J2K));
    if (!codec) {
        why = "no OpenJPEG decoder";
        return std::nullopt;
    }
    std::string error = "OpenJPEG failed";
    opj_set_error_handler(codec.get(), keepError, &error);
    opj_set_warning_handler(codec.get(), ignoreMessage, nullptr);
    opj_set_info_handler(codec.get(), ignoreMessage, nullptr);
    opj_dparameters_t parameters;
    opj_set_default_decoder_parameters(&parameters);
    Source source{data, size};
    std::unique_ptr<opj_stream_t, StreamDeleter> stream(opj_stream_create(1 << 16, OPJ_TRUE));
    if (!stream || !opj_setup_decoder(codec.get(), &parameters)) {
        why = error;
        return std::nullopt;
    }
    opj_stream_set_user_data(stream.get(), &source, nullptr);
    opj_stream_set_user_data_length(stream.get(), size);
    opj_stream_set_read_function(stream.get(), readSource);
    opj_stream_set_skip_function(stream.get(), skipSource);
    opj_stream_set_seek_function(stream.get(), seekSource);
    opj_image_t* raw = nullptr;
    if (!opj_read_header(stream.get(), codec.get(), &raw)) {
        opj_image_destroy(raw);
        why = error;
        return std::nullopt;
    }
    std::unique_ptr<opj_image_t, ImageDeleter> image(raw);
    // Nothing to ignore: MuPDF's own decode is right.
    if (channels != 0 && image->numcomps <= channels) return std::nullopt;
    // The header's size bounds what decoding allocates (4 bytes a sample, every component).
    const uint64_t width = image->x1 - image->x0, height = image->y1 - image->y0;
    if (width == 0 || height == 0 || width * height > maxPixels) {
        why = "JPX image over the pixel limit";
        return std::nullopt;
    }
    // OpenJPEG holds every component at 4 bytes a sample (a codestream may declare thousands):
    // at most kMaxComponents, and no more samples than an RGBA image at the pixel limit.
    if (image->numcomps > kMaxComponents || width * height * image->numcomps > 4 * maxPixels) {
        why = "JPX image with more components than the importer decodes";
        return std::nullopt;
    }
    if (!opj_decode(codec.get(), stream.get(), image.get()) ||
        !opj_end_decompress(codec.get(), stream.get())) {
        why = error;
        return std::nullopt;
    }
    // The color space (colr box) and the channel definitions (cdef) apply as it decodes.
    switch (image->color_space) {
    case OPJ_CLRSPC_GRAY: space = JpxSpace::kGray; break;
    case OPJ_CLRSPC_SRGB: space = JpxSpace::kRgb; break;
    case OPJ_CLRSPC_CMYK: space = JpxSpace::kCmyk; break;
    case OPJ_CLRSPC_SYCC:
    case OPJ_CLRSPC_EYCC: why = "JPX image in a YCC color space"; return std::nullopt;
    default: space = JpxSpace::kUnknown; break;
    }
    if (channels == 0) {
        channels = space == JpxSpace::kGray   ? 1
                   : space == JpxSpace::kRgb  ? 3
                   : space == JpxSpace::kCmyk ? 4
                                              : 0;
        if (channels == 0) {
            why = "JPX image without a color space of its own";
            return std::nullopt;
        }
        if (image->numcomps <= channels) return std::nullopt;
    }
    // The color components: those a channel definition does not mark as opacity, in order.
    std::vector<const opj_image_comp_t*> color;
    for (OPJ_UINT32 c = 0; c < image->numcomps && color.size() < channels; ++c)
        if (image->comps[c].alpha == 0) color.push_back(&image->comps[c]);
    if (color.size() < channels) {
        why = "JPX image with fewer color components than its color space";
        return std::nullopt;
    }
    const opj_image_comp_t& first = *color[0];
    for (const opj_image_comp_t* c : color)
        if (c->dx != 1 || c->dy != 1 || c->w != first.w || c->h != first.h || c->data == nullptr ||
            c->prec == 0 || c->prec > 31) {
            why = "JPX image with subsampled or unequal components";
            return std::nullopt;
        }
    JpxColor out;
    out.width = first.w;
    out.height = first.h;
    out.channels = channels;
    out.samples.resize(size_t(out.width) * out.height * channels);
    for (uint32_t c = 0; c < channels; ++c) {
        const opj_image_comp_t& comp = *color[c];
        const int64_t offset = comp.sgnd ? int64_t(1) << (comp.prec - 1) : 0;
        const int64_t max = (int64_t(1) << comp.prec) - 1;
        const size_t count = size_t(out.width) * out.height;
        for (size_t i = 0; i < count; ++i) {
            const int64_t v = std::clamp<int64_t>(int64_t(comp.data[i]) + offset, 0, max);
            out.samples[i * channels + c] = uint8_t((v * 255 + max / 2) / max);
        }
    }
    return out;
}

} // namespace

std::optional<JpxColor> decodeJpxColor(const uint8_t* data, size_t size, uint32_t channels,
                                       uint64_t maxPixels, JpxSpace& space,
                                       std::string& why) noexcept {
    try {
        return decode(data, size, channels, maxPixels, space, why);
    } catch (...) {
        why = "out of memory decoding a JPX image";
        return std::nullopt;
    }
}

} // namespace tessera::import
