#pragma once
/// \file
/// JPEG 2000 (JPXDecode) color channels through OpenJPEG, straight, for the case MuPDF 1.21
/// gets wrong: a JPX image whose codestream carries an extra (opacity) channel but whose image
/// dictionary has no /SMaskInData, or /SMaskInData 0. PDF 32000-1 §7.4.9 and Table 89: the
/// channel is then ignored and the image is opaque. MuPDF applies it anyway and premultiplies
/// by it, which loses the color where it is 0, so the color has to be decoded afresh.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tessera::import {

/// A JPX image's own color space (its JP2 colr box or, in a raw codestream, none).
enum class JpxSpace { kUnknown, kGray, kRgb, kCmyk };

/// `channels` color components of `width` × `height` pixels, 8 bits each, interleaved, rows
/// top to bottom.
struct JpxColor {
    uint32_t width = 0, height = 0, channels = 0;
    std::vector<uint8_t> samples;
};

/// Decodes the JP2 file or raw codestream at `data` and keeps its first `channels` color
/// components (those not defined as opacity by a channel definition box), each scaled to 8
/// bits from its own precision (signed ones offset to unsigned). `channels` 0: as many as the
/// JPX's own color space has (reported in `space`; unknown takes none). Only an image with
/// components beyond those is decoded: otherwise, and where OpenJPEG fails, the image has
/// fewer color components, a component is subsampled or sized unlike the first, it is in a
/// YCC color space (converting it is MuPDF's job), it has more than `maxPixels` pixels, or more
/// than 32 components or 4 × `maxPixels` samples in all, the
/// result is empty, with the reason in `why` (empty when there was nothing to ignore).
/// Never throws: out of memory is a reason too.
std::optional<JpxColor> decodeJpxColor(const uint8_t* data, size_t size, uint32_t channels,
                                       uint64_t maxPixels, JpxSpace& space,
                                       std::string& why) noexcept;

} // namespace tessera::import
