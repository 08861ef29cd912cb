#include "encoded_images.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <cstdio>
#include <cstdlib>
#include <jpeglib.h>
#include <stdexcept>

namespace tessera::testing {

std::vector<uint8_t> encodeImage(const std::string& format, uint32_t width, uint32_t height,
                                 uint32_t channels, const void* samples, uint32_t bits, bool alpha,
                                 bool cmyk) {
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput output(bytes);
    auto out = OIIO::ImageOutput::create(format);
    if (!out) throw std::runtime_error("no OIIO writer for " + format);
    const OIIO::TypeDesc type = bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(int(width), int(height), int(channels), type);
    spec.alpha_channel = alpha ? int(channels) - 1 : -1;
    spec.attribute("oiio:UnassociatedAlpha", 1); // the samples are straight
    if (format == "jpeg") spec.attribute("Compression", "jpeg:100");
    if (format == "jpeg") spec.attribute("jpeg:subsampling", "4:4:4");
    if (cmyk) {
        spec.attribute("tiff:ColorSpace", "CMYK");
        spec.channelnames = {"C", "M", "Y", "K"};
        if (alpha) spec.channelnames.push_back("A");
    }
    out->set_ioproxy(&output);
    if (!out->open("memory." + format, spec) || !out->write_image(type, samples) || !out->close())
        throw std::runtime_error("OIIO failed to write " + format + ": " + out->geterror());
    return std::vector<uint8_t>(bytes.begin(), bytes.end());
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
