// JPX images with an opacity channel: /SMaskInData decides whether it is used (PDF 32000-1
// Table 89), which MuPDF 1.21 does not honour (client/import/src/jpx_decoder.h).
#include "jpx_decoder.h"
#include "test_pdf.h"

#include <cstring>
#include <gtest/gtest.h>
#include <openjpeg.h>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::commandsWithTag;
using test::importOrFail;
using test::makePdf;
using test::streamObject;

/// A lossless JP2 file of `width` × `height` pixels in sRGB with `components` components
/// (3, or 4 with the last defined as opacity), from `samples`
/// (interleaved, rows top to bottom).
std::string encodeJp2(uint32_t width, uint32_t height, uint32_t components,
                      const std::vector<uint8_t>& samples) {
    std::vector<opj_image_cmptparm_t> parameters(components);
    for (opj_image_cmptparm_t& p : parameters) {
        std::memset(&p, 0, sizeof p);
        p.dx = p.dy = 1;
        p.w = width;
        p.h = height;
        p.prec = 8;
    }
    opj_image_t* image = opj_image_create(components, parameters.data(), OPJ_CLRSPC_SRGB);
    image->x1 = width;
    image->y1 = height;
    for (uint32_t c = 0; c < components; ++c)
        for (uint32_t i = 0; i < width * height; ++i)
            image->comps[c].data[i] = samples[i * components + c];
    // The fourth is opacity (a channel definition box says so), as MuPDF wants it.
    if (components >= 4) image->comps[3].alpha = 1;
    opj_cparameters_t settings;
    opj_set_default_encoder_parameters(&settings);
    settings.numresolution = 1;
    opj_codec_t* codec = opj_create_compress(OPJ_CODEC_JP2);
    EXPECT_TRUE(opj_setup_encoder(codec, &settings, image));
    // The JP2 writer seeks back to patch box lengths: writes go where the stream is.
    struct Sink {
        std::string bytes;
        size_t at = 0;
    } out;
    opj_stream_t* stream = opj_stream_create(1 << 16, OPJ_FALSE);
    opj_stream_set_user_data(stream, &out, nullptr);
    opj_stream_set_write_function(stream, [](void* data, OPJ_SIZE_T bytes, void* user) {
        auto* s = static_cast<Sink*>(user);
        if (s->bytes.size() < s->at + bytes) s->bytes.resize(s->at + bytes);
        std::memcpy(s->bytes.data() + s->at, data, bytes);
        s->at += bytes;
        return bytes;
    });
    opj_stream_set_skip_function(stream, [](OPJ_OFF_T bytes, void* user) -> OPJ_OFF_T {
        static_cast<Sink*>(user)->at += static_cast<size_t>(bytes);
        return bytes;
    });
    opj_stream_set_seek_function(stream, [](OPJ_OFF_T to, void* user) -> OPJ_BOOL {
        static_cast<Sink*>(user)->at = static_cast<size_t>(to);
        return OPJ_TRUE;
    });
    EXPECT_TRUE(opj_start_compress(codec, image, stream));
    EXPECT_TRUE(opj_encode(codec, stream));
    EXPECT_TRUE(opj_end_compress(codec, stream));
    opj_stream_destroy(stream);
    opj_destroy_codec(codec);
    opj_image_destroy(image);
    return out.bytes;
}

/// 2 × 2: the top row red, opaque; the bottom row blue with its extra component 0.
std::vector<uint8_t> redOverBlue() {
    return {255, 0, 0, 255, 255, 0, 0, 255, 0, 0, 255, 0, 0, 0, 255, 0};
}

TEST(ImporterJpx, TheOpacityChannelIsUsedOnlyWhereSMaskInDataSaysSo) {
    const std::string jp2 = encodeJp2(2, 2, 4, redOverBlue());
    auto image = [&](const std::string& extra) {
        return streamObject("/Type /XObject /Subtype /Image /Width 2 /Height 2 "
                            "/ColorSpace /DeviceRGB /BitsPerComponent 8 /Filter /JPXDecode" +
                                extra,
                            jp2);
    };
    const ImportResult r =
        importOrFail(makePdf("q 10 0 0 10 0 0 cm /Im0 Do Q q 10 0 0 10 20 0 cm /Im1 Do Q "
                             "q 10 0 0 10 40 0 cm /Im2 Do Q\n",
                             "/XObject << /Im0 5 0 R /Im1 6 0 R /Im2 7 0 R >>",
                             {image(""), image(" /SMaskInData 0"), image(" /SMaskInData 1")}),
                     "pdf");
    const auto draws = commandsWithTag(r.list, CommandTag::kDrawImage);
    ASSERT_EQ(draws.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        const dl::Image& im = r.list.data().images[draws[i].resource];
        ASSERT_EQ(im.width, 2u);
        ASSERT_EQ(im.height, 2u);
        if (i < 2) {
            // No /SMaskInData, or 0: the extra component is ignored; the blue row is there.
            EXPECT_FALSE(im.hasAlpha) << "image " << i;
            ASSERT_EQ(im.pixels.size(), 12u);
            EXPECT_EQ(std::vector<uint8_t>(im.pixels.begin(), im.pixels.begin() + 3),
                      (std::vector<uint8_t>{255, 0, 0}));
            EXPECT_EQ(std::vector<uint8_t>(im.pixels.begin() + 6, im.pixels.begin() + 9),
                      (std::vector<uint8_t>{0, 0, 255}))
                << "image " << i;
        } else {
            // /SMaskInData 1: it is the image's opacity.
            EXPECT_TRUE(im.hasAlpha);
            ASSERT_EQ(im.pixels.size(), 16u);
            EXPECT_EQ(im.pixels[3], 255);
            EXPECT_EQ(im.pixels[11], 0);
        }
    }
    EXPECT_EQ(test::warningCount(r, "JPX image whose opacity channel SMaskInData 0 ignores "
                                    "drawn with it"),
              0u);
}

TEST(ImporterJpx, AnImageWithoutAnExtraComponentIsLeftToMuPdf) {
    // Three components for RGB: nothing to ignore, so nothing is decoded afresh.
    const std::vector<uint8_t> rgb = {255, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 255};
    const std::string jp2 = encodeJp2(2, 2, 3, rgb);
    JpxSpace space = JpxSpace::kUnknown;
    std::string why;
    EXPECT_FALSE(decodeJpxColor(reinterpret_cast<const uint8_t*>(jp2.data()), jp2.size(), 3,
                                1u << 20, space, why));
    EXPECT_TRUE(why.empty()) << why;
}

TEST(ImporterJpx, TheDecoderKeepsTheColorAndRefusesWhatItCannot) {
    const std::string jp2 = encodeJp2(2, 2, 4, redOverBlue());
    const auto* data = reinterpret_cast<const uint8_t*>(jp2.data());
    JpxSpace space = JpxSpace::kUnknown;
    std::string why;
    // From the JPX's own color space (sRGB: three channels), the extra one dropped.
    const auto color = decodeJpxColor(data, jp2.size(), 0, 1u << 20, space, why);
    ASSERT_TRUE(color) << why;
    EXPECT_EQ(space, JpxSpace::kRgb);
    EXPECT_EQ(color->samples, (std::vector<uint8_t>{255, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 255}));
    // At the pixel limit it decodes; one pixel under it, it does not.
    EXPECT_TRUE(decodeJpxColor(data, jp2.size(), 3, 4, space, why));
    EXPECT_FALSE(decodeJpxColor(data, jp2.size(), 3, 3, space, why));
    EXPECT_EQ(why, "JPX image over the pixel limit");
    // Samples: 4 pixels × 4 components = 16 = 4 × the pixel limit of 4; a 5-component image
    // of as many pixels would be over it.
    const std::string five = encodeJp2(2, 2, 5, std::vector<uint8_t>(20, 128));
    EXPECT_FALSE(decodeJpxColor(reinterpret_cast<const uint8_t*>(five.data()), five.size(), 3, 4,
                                space, why));
    EXPECT_EQ(why, "JPX image with more components than the importer decodes");
    EXPECT_TRUE(decodeJpxColor(reinterpret_cast<const uint8_t*>(five.data()), five.size(), 3, 5,
                               space, why))
        << why;
    // Components: 32 decode, 33 are refused from the header.
    for (const uint32_t components : {32u, 33u}) {
        const std::string many = encodeJp2(1, 1, components, std::vector<uint8_t>(components, 128));
        const auto decoded = decodeJpxColor(reinterpret_cast<const uint8_t*>(many.data()),
                                            many.size(), 3, 1u << 20, space, why);
        EXPECT_EQ(decoded.has_value(), components == 32) << components << ": " << why;
    }
    EXPECT_EQ(why, "JPX image with more components than the importer decodes");
    // Truncated data: OpenJPEG's error, no crash.
    why.clear();
    EXPECT_FALSE(decodeJpxColor(data, jp2.size() / 2, 3, 1u << 20, space, why));
    EXPECT_FALSE(why.empty());
    why.clear();
    EXPECT_FALSE(decodeJpxColor(data, 7, 3, 1u << 20, space, why));
    EXPECT_FALSE(why.empty());
}

} // namespace
} // namespace tessera::import
