#pragma once
/// \file
/// Color management: display-list colors into a job's output space, once per job when it is
/// prepared, never per pixel (PDF 32000-1:2008 §8.6, §10; paper §5). ICC through lcms2.

#include "tessera/dl/display_list.h"
#include "tessera/render/render_target.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace tessera::render {

/// The most output channels a job may have: CMYK + 32 spots (dl::Limits::maxColorants) + alpha.
inline constexpr uint32_t kMaxOutputInks = 4 + 32;

/// Where a job's colors go.
struct OutputSpace {
    enum class Process : uint8_t {
        kRgb = 0, ///< sRGB (r, g, b)
        kCmyk = 1 ///< C, M, Y, K through the CMYK output profile, then `spots`
    };
    Process process = Process::kRgb;
    /// kCmyk: spot colorants after CMYK, in channel order (unique, not a process name, "All" or
    /// "None").
    std::vector<std::string> spots;
    /// kCmyk: the output-intent ICC profile (a CMYK output or device-link-free printer profile);
    /// null = the display list's CMYK output intent (DisplayListData::outputIntent) if it has
    /// one, else the default CMYK profile (Ghostscript's default_cmyk.icc from libgs-common, in
    /// /usr/share/color/icc/ghostscript or the directory the environment variable
    /// TESSERA_ICC_DIR names). kRgb: the profile DeviceCMYK is read in, null = the same choice.
    std::shared_ptr<const std::vector<uint8_t>> cmykProfile;

    /// 3 for kRgb, 4 + spots for kCmyk (alpha not counted).
    uint32_t inks() const { return process == Process::kRgb ? 3u : 4u + uint32_t(spots.size()); }
};

/// The default CMYK output profile's path: $TESSERA_ICC_DIR or the libgs-common directory,
/// then default_cmyk.icc.
std::string defaultCmykProfilePath();

/// Every spot colorant `list` uses (Separation and DeviceN colorant names other than the process
/// names Cyan/Magenta/Yellow/Black, "All" and "None"), each once, in order of first use: what
/// `--spots all` renders.
std::vector<std::string> collectSpots(const dl::DisplayList& list);

/// One bit per ink channel of an output with `inks` inks (ColorConverter::namedChannels' mask).
inline uint64_t allInkChannels(uint32_t inks) {
    return inks >= 64 ? ~uint64_t{0} : (uint64_t{1} << inks) - 1;
}

/// Converts the colors of one display list into one OutputSpace. Built once per job: it takes
/// the profiles and lcms2 transforms it needs from a process-wide cache (the default CMYK
/// profile read once, profiles and transforms shared by content, the least recently used of
/// the transforms dropped beyond a bound), so that only the first job to need a transform
/// builds it (a few ms) and a later create() costs microseconds. convert(), convertMany(),
/// marks() and proofToRgb() are const and thread-safe (the transforms are built with
/// cmsFLAGS_NOCACHE, so lcms2 keeps no per-call state in them); so is create().
///
/// Rules, for kCmyk output:
/// - DeviceCMYK: as is (no profile round trip, so K-only black stays K-only).
/// - DeviceGray: K = 1 − gray, C = M = Y = 0 (PDF §10.3.4).
/// - DeviceRGB (sRGB) and ICC-based spaces: through lcms2 into the CMYK output profile
///   (relative colorimetric with black-point compensation unless a test against Ghostscript
///   says otherwise); an ICC space whose profile is CMYK and equals the output profile is as is.
/// - Separation / DeviceN: each colorant that is in `spots` or is a process name goes to its
///   channel; "None" colorants are dropped; Separation "All" sets every ink channel to the tint.
///   A space with a colorant that has no channel goes entirely through its alternate space and
///   tint transform (§8.6.6.4–5), then by these rules. (A Separation "None" thus converts to
///   no ink at all; §8.6.6.4 says it never marks: marks() is false for it, and a renderer
///   skips its paints.)
/// Output intents (PDF 32000-1 §14.11.5, DisplayListData::outputIntent): a CMYK intent is the
/// CMYK profile above unless the job names one; an RGB intent is the profile DeviceRGB is read
/// in, and for kRgb output a gray intent is DeviceGray's — except that an intent that reads as
/// the built-in rule (sRGB; gray as g, g, g) within one 8-bit step keeps the rule's exact
/// values (PDF/A files' sRGB intents).
/// For kRgb output: DeviceRGB as is; DeviceGray as g, g, g; DeviceCMYK through the CMYK profile
/// (`cmykProfile` or the default) to sRGB; ICC-based through lcms2 to sRGB; Separation/DeviceN
/// through the alternate. Values are clamped to [0, 1]. Indexed spaces do not exist in the display
/// list (importers resolve them).
class ColorConverter {
  public:
    /// Errors: kInvalidArgument when an ICC profile of the list or `output.cmykProfile` cannot
    /// be opened or has the wrong number of components (naming which), or `output.spots`
    /// breaks its rules; kUnavailable when the default CMYK profile is missing from the system
    /// (both process kinds need it unless `cmykProfile` is given).
    static Result<std::unique_ptr<ColorConverter>> create(const dl::DisplayList& list,
                                                          const OutputSpace& output);
    virtual ~ColorConverter() = default;

    const OutputSpace& output() const { return mOutput; }

    /// `components` (the space's component count, each in its range) of display-list color
    /// space `space` into `out`: output().inks() values in [0, 1] — r, g, b for kRgb;
    /// uncomplemented ink amounts C, M, Y, K, spots… for kCmyk.
    virtual void convert(uint32_t space, std::span<const float> components,
                         std::span<float> out) const = 0;

    /// convert() of `count` colors of `space` at once, for images: `components` holds them
    /// packed (the space's component count each), `out` receives count × output().inks()
    /// floats, the same values convert() gives color by color. Spaces that go through lcms2
    /// take one cmsDoTransform per batch of up to 16,384 colors (a Separation/DeviceN through
    /// such an alternate too, after its tint transform), the others a plain loop.
    virtual void convertMany(uint32_t space, const float* components, size_t count,
                             float* out) const = 0;

    /// False for a space that never marks the page: a Separation whose colorant is "None" or
    /// a DeviceN whose colorants are all "None" (PDF §8.6.6.4–5). Renderers skip paints in
    /// it (for kRgb output convert() would give its alternate's color). True for every other.
    virtual bool marks(uint32_t space) const = 0;

    /// The ink channels a color of `space` names, one bit per output channel (bit i = ink i),
    /// for overprint (PDF 32000-1:2008 §11.7.4.2–3): a Separation or DeviceN whose colorants
    /// have channels names those (Separation "All": every one); every other space, and one
    /// that goes through its alternate, names the four process channels — with
    /// `nonzeroOverprint` (OPM 1, §11.7.4.4) a DeviceCMYK color only those of its components
    /// that are not 0. For kRgb output: every channel (overprint does not apply).
    virtual uint64_t namedChannels(uint32_t space, std::span<const float> components,
                                   bool nonzeroOverprint) const = 0;

    /// A screen proof of NChannel pixels (paper §5: the conversion happens on the final CMYK
    /// result): `count` pixels of output().inks() + 1 floats each (premultiplied uncomplemented
    /// ink, then alpha, the NChannelImage layout) into premultiplied sRGB + alpha, 4 floats
    /// each. Spots are replaced by their alternates' CMYK (from the list's Separation/DeviceN
    /// spaces naming them; a spot no space names is shown as black ink of its tint, K = tint) and
    /// mixed with the process inks multiplicatively (1 − Π(1 − ink)), then the CMYK goes
    /// through the output profile to sRGB (16-bit lcms2 transform, built on the first proof in
    /// the process with that output profile, ~30 ms, and cached; then ~60–100 ns a pixel). For
    /// kRgb output it copies `inks` (already premultiplied sRGB + alpha).
    virtual void proofToRgb(const float* inks, size_t count, float* rgba) const = 0;

  protected:
    explicit ColorConverter(OutputSpace output) : mOutput(std::move(output)) {}
    OutputSpace mOutput;
};

/// The sRGB proof of a whole NChannel image (ColorConverter::proofToRgb, row by row), as
/// premultiplied RGBA8. `cmykProfile` as OutputSpace::cmykProfile (null = the default).
/// Errors: ColorConverter::create()'s.
Result<RgbaImage> proofImage(const dl::DisplayList& list, const NChannelImage& image,
                             std::shared_ptr<const std::vector<uint8_t>> cmykProfile = nullptr);

} // namespace tessera::render
