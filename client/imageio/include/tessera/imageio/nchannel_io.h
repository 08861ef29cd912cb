#pragma once
/// \file
/// NChannel (CMYK + spot) print output: a separated TIFF, a Netpbm PAM, and one grayscale TIFF per
/// ink as Ghostscript's tiffsep device writes them; plus a gray-plane reader for comparing
/// separations. The input is render::NChannelImage: per pixel C, M, Y, K, the spots, alpha; 8 or
/// 16 bits; premultiplied ink (channel = alpha × ink = the ink printed on white paper), not
/// complemented.
///
/// All functions are thread-safe (no shared state) and never throw; failures come back as a
/// Status whose message names the path and the library's own error text. Nothing is printed.

#include "tessera/render/render_target.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tessera::imageio {

/// Writers refuse images with more inks than this (process + spots), kLimitExceeded. PDF's DeviceN
/// implementation limit is 32 colorants (PDF 32000-1, Annex C.2), so 64 leaves room.
inline constexpr uint32_t kMaxNChannelInks = 64;
/// Writers refuse images wider or taller than this, kLimitExceeded (OpenImageIO's TIFF bound).
inline constexpr uint32_t kMaxNChannelSide = 1u << 20;
/// writeNChannelTiff() refuses ink names over this many bytes in all, each with its NUL,
/// kLimitExceeded: libtiff takes the InkNames byte count as a uint16.
inline constexpr size_t kMaxTiffInkNamesBytes = 65535;
/// Tile edge of writeNChannelTiff(), in pixels (TIFF needs a multiple of 16).
inline constexpr uint32_t kNChannelTiffTile = 256;
/// writeSeparations() refuses a file name (the prefix's last component plus "(ink).tif") longer
/// than this many bytes, kLimitExceeded: NAME_MAX on Linux file systems.
inline constexpr size_t kMaxSeparationFileNameBytes = 255;
/// readGrayPlane() refuses images over this many pixels (1 GiB of floats), kLimitExceeded.
inline constexpr uint64_t kMaxGrayPlanePixels = 1ull << 28;

/// Writes `image` as a print TIFF: PhotometricInterpretation 5 (separated), one sample per ink in
/// channel order (C, M, Y, K, then the spots), image.depth() bits, LZW (no predictor: MuPDF
/// 1.21 misreads a 16-bit multi-sample one), kNChannelTiffTile² tiles. Without spots InkSet is 1
/// (CMYK, no InkNames, as TIFF 6.0 asks); with spots InkSet is 2 (multi-ink) with InkNames "Cyan",
/// "Magenta", "Yellow", "Black", the spot names, and NumberOfInks. Alpha is dropped: premultiplied
/// ink is what the press prints over the paper. `iccProfile`, when not empty, is embedded as the
/// ICCProfile tag (34675), byte for byte. Written with libtiff directly: OpenImageIO 2.4's TIFF
/// writer turns every separated image into 8 bits. Classic TIFF, or BigTIFF above 4000 MiB of
/// samples (as OpenImageIO does). Errors: kInvalidArgument (empty image, an ink name with NUL,
/// which InkNames cannot hold), kLimitExceeded (kMaxNChannelInks, kMaxNChannelSide,
/// kMaxTiffInkNamesBytes), kIo (with the path and the reason), kOutOfMemory. A failed write removes
/// the partial file.
Status writeNChannelTiff(const std::string& path, const render::NChannelImage& image,
                         std::span<const uint8_t> iccProfile);

/// Writes `image` as a Netpbm PAM (P7): WIDTH, HEIGHT, DEPTH = inks + 1, MAXVAL 255 or 65535
/// (16-bit samples big-endian, as PAM requires), TUPLTYPE CMYK_ALPHA without spots (the header
/// `mutool draw -c cmyka -o x.pam` writes, byte for byte) or DEVN_ALPHA with spots (no Netpbm
/// type exists; Ghostscript's ETS tool reads "DEVN" PAMs). The ink samples are straight
/// (un-premultiplied: round(ink × MAXVAL / alpha), 0 where alpha is 0), as PAM's _ALPHA tuple
/// types and mutool's writer have them; the last sample is alpha. Spot names are not stored
/// (PAM has no field for them). Errors: kInvalidArgument (empty image), kLimitExceeded (as
/// writeNChannelTiff), kIo (path and strerror), kOutOfMemory. A failed write removes the file.
Status writeNChannelPam(const std::string& path, const render::NChannelImage& image);

/// The file name of ink `inkName`'s separation: `prefix + "(" + escaped + ").tif"`, as
/// `gs -sDEVICE=tiffsep -sOutputFile=PREFIX.tif` names them (gs strips the ".tif" that this
/// function's prefix does not have). Escaping, byte by byte, as %XX with uppercase hex: '%', '/',
/// '\\', ':', NUL and bytes >= 0x7F (exactly what Ghostscript 10.0 escapes on Unix), and also the
/// control bytes 0x01–0x1F, which Ghostscript leaves raw. Every other byte, spaces included, is
/// kept. The escaping is injective and its result never contains '/', so the file always lies in
/// the prefix's directory. Pure; thread-safe.
std::string separationFileName(const std::string& prefix, const std::string& inkName);

/// Writes one grayscale TIFF per ink, named by separationFileName(): process inks first, then the
/// spots, in channel order. Each is like a tiffsep separation: one sample, image.depth() bits,
/// PhotometricInterpretation 1 (min-is-black), LZW, strips; value = 1 − ink (255 or 65535 = no
/// ink, 0 = full ink), the premultiplied ink over white paper. Alpha is dropped. The prefix is
/// used as given; its directory must exist. Errors: kInvalidArgument (empty image; two inks with
/// the same name, which would write one file twice), kLimitExceeded (as writeNChannelTiff, and
/// kMaxSeparationFileNameBytes), kIo (path and OpenImageIO's error text), kOutOfMemory. All names
/// are checked before the first file is written; files written before an I/O error are left.
Status writeSeparations(const std::string& prefix, const render::NChannelImage& image);

/// A single-channel image as floats, row-major: sample (x, y) is samples[y × width + x].
struct GrayPlane {
    uint32_t width = 0, height = 0;
    std::vector<float> samples;

    float at(uint32_t x, uint32_t y) const { return samples[size_t(y) * width + x]; }
};

/// Reads a one-channel image (8- or 16-bit gray TIFF, PNG, or anything else OpenImageIO reads)
/// with its samples in [0, 1], 0 = black and 1 = white: stored / 255 or / 65535, exactly, for
/// min-is-black files such as tiffsep's separations (so 1 = no ink). OpenImageIO flips a
/// min-is-white TIFF into the same convention (stored 0 reads as 1). Errors: kNotFound (no such
/// file), kUnsupported (not one channel), kLimitExceeded (kMaxGrayPlanePixels), kIo (path and
/// OpenImageIO's error text), kOutOfMemory.
Result<GrayPlane> readGrayPlane(const std::string& path);

} // namespace tessera::imageio
