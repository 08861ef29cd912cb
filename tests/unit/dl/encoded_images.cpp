#include "encoded_images.h"

#include "tessera/codec/load.h"

#include <cstdio>
#include <cstdlib>
#include <jpeglib.h>
#include <stdexcept>

namespace tessera::testing {

std::vector<uint8_t> encodeImage(const std::string& format, uint32_t width, uint32_t height,
                                 uint32_t channels, const void* samples, uint32_t bits, bool alpha,
                                 bool cmyk) {
    auto codecs = codec::codecs();
    if (!codecs) throw std::runtime_error(codecs.status().toString());
    std::string why;
    auto out = (*codecs)->create("memory." + format, true, why);
    if (!out) throw std::runtime_error("no writer for " + format + ": " + why);
    const codec::SampleType type =
        bits == 16 ? codec::SampleType::kUInt16 : codec::SampleType::kUInt8;
    codec::ImageSpec spec;
    spec.width = int(width);
    spec.height = int(height);
    spec.channels = int(channels);
    spec.format = type;
    spec.alphaChannel = alpha ? int(channels) - 1 : -1;
    spec.set("oiio:UnassociatedAlpha", 1); // the samples are straight
    if (format == "jpeg") spec.set("Compression", std::string("jpeg:100"));
    if (format == "jpeg") spec.set("jpeg:subsampling", std::string("4:4:4"));
    if (cmyk) {
        spec.set("tiff:ColorSpace", std::string("CMYK"));
        spec.channelNames = {"C", "M", "Y", "K"};
        if (alpha) spec.channelNames.push_back("A");
    }
    if (!out->open(spec) || !out->writeImage(type, samples) || !out->close())
        throw std::runtime_error("failed to write " + format + ": " + out->error());
    return out->takeBytes();
}

std::vector<uint8_t> encodeCmykJpeg(uint32_t width, uint32_t height,
                                    const std::vector<uint8_t>& inks) {
    jpeg_compress_struct info;
    jpeg_error_mgr errors;
    info.err = jpeg_std_error(&errors); // errors exit(): acceptable in a test helper
    jpeg_create_compress(&info);
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&info, &buffer, &size);
    info.image_width = width;
    info.image_height = height;
    info.input_components = 4;
    info.in_color_space = JCS_CMYK;
    jpeg_set_defaults(&info);
    jpeg_set_colorspace(&info, JCS_CMYK); // writes the Adobe marker
    jpeg_set_quality(&info, 100, TRUE);
    for (int c = 0; c < 4; ++c)
        info.comp_info[c].h_samp_factor = info.comp_info[c].v_samp_factor = 1;
    jpeg_start_compress(&info, TRUE);
    std::vector<uint8_t> row(size_t{width} * 4);
    for (uint32_t y = 0; y < height; ++y) {
        for (size_t i = 0; i < row.size(); ++i)
            row[i] = uint8_t(255 - inks[size_t{y} * row.size() + i]); // Photoshop's inversion
        JSAMPROW rows[1] = {row.data()};
        jpeg_write_scanlines(&info, rows, 1);
    }
    jpeg_finish_compress(&info);
    jpeg_destroy_compress(&info);
    std::vector<uint8_t> bytes(buffer, buffer + size);
    std::free(buffer);
    return bytes;
}

} // namespace tessera::testing
