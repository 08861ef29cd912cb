// CMYK (and YCCK) JPEG files through libjpeg: OpenImageIO 2.4's JPEG reader converts them to
// RGB itself and cannot give the inks. libjpeg reports errors by longjmp out of error_exit; each
// function below that calls it sets its own jump point and keeps only trivially destructible
// values in its frame, so the jump skips no destructor.
#include "image_sample_source.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <jpeglib.h>
#include <vector>

namespace tessera::render::detail {
namespace {

/// libjpeg's state, at a fixed address (client_data points at it).
struct JpegState {
    jpeg_decompress_struct info;
    jpeg_error_mgr errors;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
    bool created;
};

[[noreturn]] void errorExit(j_common_ptr info) {
    auto* state = static_cast<JpegState*>(info->client_data);
    (*info->err->format_message)(info, state->message);
    std::longjmp(state->jump, 1);
}

/// Warnings (a truncated file, say) are not printed; libjpeg pads what is missing.
void ignoreMessage(j_common_ptr, int) {}

/// Reads the header and starts decompressing to CMYK. False (and a message) on error.
bool startDecompress(JpegState& s, const uint8_t* bytes, size_t size) {
    std::memset(&s, 0, sizeof s);
    s.info.err = jpeg_std_error(&s.errors);
    s.errors.error_exit = errorExit;
    s.errors.emit_message = ignoreMessage;
    s.info.client_data = &s;
    if (setjmp(s.jump) != 0) return false;
    jpeg_create_decompress(&s.info);
    s.created = true;
    jpeg_mem_src(&s.info, bytes, static_cast<unsigned long>(size));
    jpeg_read_header(&s.info, TRUE);
    s.info.out_color_space = JCS_CMYK; // libjpeg turns YCCK into CMYK
    jpeg_start_decompress(&s.info);
    return true;
}

bool readScanline(JpegState& s, uint8_t* row) {
    if (setjmp(s.jump) != 0) return false;
    JSAMPROW rows[1] = {row};
    if (jpeg_read_scanlines(&s.info, rows, 1) != 1) {
        std::strcpy(s.message, "no more scanlines");
        return false;
    }
    return true;
}

void destroy(JpegState& s) {
    if (s.created) jpeg_destroy_decompress(&s.info);
    s.created = false;
}

class CmykJpegSamples final : public SampleSource {
  public:
    CmykJpegSamples(std::span<const uint8_t> bytes, uint32_t width, uint32_t height)
        : mBytes(bytes), mWidth(width), mHeight(height), mScanline(size_t{width} * 4) {
        std::memset(&mState, 0, sizeof mState);
    }
    CmykJpegSamples(const CmykJpegSamples&) = delete;
    CmykJpegSamples& operator=(const CmykJpegSamples&) = delete;
    ~CmykJpegSamples() override { destroy(mState); }

    /// Starts (or restarts, to go back) at the first scanline.
    Status start() {
        destroy(mState);
        mNextRow = 0;
        if (!startDecompress(mState, mBytes.data(), mBytes.size())) return failed();
        if (mState.info.output_width != mWidth || mState.info.output_height != mHeight ||
            mState.info.output_components != 4) {
            destroy(mState);
            return Status(ErrorCode::kInvalidArgument, "the CMYK JPEG's header changed");
        }
        // Photoshop writes CMYK JPEGs inverted (0 = full ink) and marks them with its APP14
        // "Adobe" segment; readers (OpenImageIO's own CMYK → RGB among them) take the marker as
        // meaning inverted samples, and so does this one.
        mInverted = mState.info.saw_Adobe_marker != 0;
        return Status::ok();
    }

    Status read(uint32_t y0, uint32_t count, float* out) override {
        if (!mState.created || y0 < mNextRow) TESSERA_RETURN_IF_ERROR(start());
        for (; mNextRow < y0; ++mNextRow) // skip forward
            if (!readScanline(mState, mScanline.data())) return failed();
        for (uint32_t i = 0; i < count; ++i, ++mNextRow, out += mScanline.size()) {
            if (!readScanline(mState, mScanline.data())) return failed();
            for (size_t k = 0; k < mScanline.size(); ++k) {
                const uint8_t v = mInverted ? uint8_t(255 - mScanline[k]) : mScanline[k];
                out[k] = float(v) / 255.0f;
            }
        }
        return Status::ok();
    }

  private:
    Status failed() {
        const std::string why(mState.message);
        destroy(mState);
        return Status(ErrorCode::kInvalidArgument, "the CMYK JPEG does not decode: " + why);
    }

    std::span<const uint8_t> mBytes;
    uint32_t mWidth, mHeight;
    JpegState mState;
    std::vector<uint8_t> mScanline;
    uint32_t mNextRow = 0;
    bool mInverted = false;
};

} // namespace

Result<std::unique_ptr<SampleSource>> openCmykJpeg(std::span<const uint8_t> bytes, uint32_t width,
                                                   uint32_t height) {
    auto source = std::make_unique<CmykJpegSamples>(bytes, width, height);
    TESSERA_RETURN_IF_ERROR(source->start());
    return std::unique_ptr<SampleSource>(std::move(source));
}

} // namespace tessera::render::detail
