#pragma once
/// \file
/// Internal to tessera::render_common: the lcms2 pieces ColorConverter is built from — a
/// context that records lcms errors instead of printing them, owned profile and transform
/// handles, and a float transform of one color or a batch at a time. icc_cache.h shares them
/// between converters.

#include "tessera/dl/status.h"

#include <cstddef>
#include <cstdint>
#include <lcms2.h>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace tessera::render::detail {

/// The directory Ghostscript's profiles (libgs-common) live in; the environment variable
/// TESSERA_ICC_DIR replaces it (tests point it elsewhere).
inline constexpr const char* kDefaultIccDir = "/usr/share/color/icc/ghostscript";
inline constexpr const char* kDefaultCmykProfileName = "default_cmyk.icc";

/// Every transform uses relative colorimetric with black-point compensation, the setting that
/// matches Ghostscript 10.0 here (default_cmyk.icc, sRGB) in both directions. Measured: PDFs of
/// `r g b rg … re f` / `c m y k k … re f` swatches rendered by gs at 72 dpi, against lcms2 with
/// intents 0, 1, 2, 3 and BPC; sum (max) of |8-bit differences|, 16-bit / float transforms:
///   DeviceRGB → `tiffsep` inks, 10 swatches × 4: 7.7 (0.8), 8.5 (0.8), 7.7 (0.8), 288.8 (27.6)
///     / float 9.9, 10.4, 9.9, 289.5 (max 1.7 for 0..2). Without BPC 101.9 (13.8) for 0..2:
///     gs makes rgb 0 0 0 a rich black with K = 0.886, which needs BPC. default_cmyk.icc has one
///     table for all three intents, so 0, 1 and 2 agree within rounding.
///   DeviceCMYK → `png16m`, 9 swatches × 3: 67.6 (20.0), 3.9 (0.5), 67.6 (20.0), 563.9 (39.2) /
///     float 67.6, 3.8 (0.5), 67.6, 564.0. Without BPC 258.5 (39.4) for 1.
inline constexpr cmsUInt32Number kIntent = INTENT_RELATIVE_COLORIMETRIC;
/// Thread safety: the lcms2 2.14 API guide says cmsDoTransform is reentrant; NOCACHE also drops
/// the transform's one-pixel cache of the last color converted, so a transform holds no state
/// that changes after creation and one transform serves many threads at once.
inline constexpr cmsUInt32Number kTransformFlags =
    cmsFLAGS_BLACKPOINTCOMPENSATION | cmsFLAGS_NOCACHE;

/// A cmsContext whose error handler records lcms's messages, so that they reach the caller in a
/// Status and never stderr. Owns the context; not movable because lcms holds a pointer to it.
class LcmsContext {
  public:
    /// Null when lcms cannot allocate a context.
    static std::unique_ptr<LcmsContext> create();
    ~LcmsContext();
    LcmsContext(const LcmsContext&) = delete;
    LcmsContext& operator=(const LcmsContext&) = delete;

    cmsContext get() const { return mContext; }
    /// The errors lcms reported since the previous call, joined by "; " ("" if none), then
    /// forgets them.
    std::string takeError();

  private:
    LcmsContext() = default;
    static void onError(cmsContext context, cmsUInt32Number code, const char* text);

    cmsContext mContext = nullptr;
    std::mutex mMutex; ///< lcms may report from any thread that uses the context
    std::string mLastError;
};

struct ProfileCloser {
    void operator()(void* profile) const { cmsCloseProfile(profile); }
};
struct TransformDeleter {
    void operator()(void* transform) const { cmsDeleteTransform(transform); }
};
using ProfileHandle = std::unique_ptr<void, ProfileCloser>;
using TransformHandle = std::unique_ptr<void, TransformDeleter>;

/// Opens a profile from memory. Errors: kInvalidArgument "<what>: cannot be opened: <lcms>".
Result<ProfileHandle> openProfile(LcmsContext& context, std::span<const uint8_t> bytes,
                                  const std::string& what);

/// The built-in sRGB profile (IEC 61966-2-1), made by lcms.
Result<ProfileHandle> openSrgb(LcmsContext& context);

/// Reads the default CMYK profile from `path` (defaultCmykProfilePath()). Errors: kUnavailable
/// naming the path and the package that ships it.
Result<std::vector<uint8_t>> readDefaultCmykProfile(const std::string& path);

/// A float transform between two profiles, one color per call. The component encodings are
/// those of the display list and of ColorConverter's output: gray, RGB and CMYK in [0, 1]
/// (scaled to lcms's 0..100 for CMYK), Lab as L 0..100, a and b about −128..127.
class FloatTransform {
  public:
    /// `what` names the source in error messages. Errors: kInvalidArgument when a profile's
    /// space is not gray, RGB, CMYK or Lab, or lcms cannot link the two profiles.
    static Result<FloatTransform> create(LcmsContext& context, cmsHPROFILE from, cmsHPROFILE to,
                                         const std::string& what);

    uint32_t inputs() const { return mInputs; }
    uint32_t outputs() const { return mOutputs; }
    /// Converts in[0..inputs) to out[0..outputs), clamped to [0, 1]. Thread-safe.
    void apply(const float* in, float* out) const;
    /// apply() on `count` colors: `in` packed (inputs() floats each), color i's outputs at
    /// out + i × outStride. One cmsDoTransform per kManyBatch colors; the same values as
    /// apply() one by one. Thread-safe.
    void applyMany(const float* in, size_t count, float* out, size_t outStride) const;
    /// The most colors one cmsDoTransform of applyMany() takes (its scratch is that many
    /// colors of inputs() + outputs() floats, ≤ 448 KiB).
    static constexpr size_t kManyBatch = 16384;

  private:
    FloatTransform() = default;
    TransformHandle mTransform;
    uint32_t mInputs = 0, mOutputs = 0;
    float mInputScale = 1.0f, mOutputScale = 1.0f; ///< display list → lcms, lcms → [0, 1]
    bool mClampInput = true;                       ///< false for Lab, whose ranges are wider
};

/// A 16-bit CMYK → RGB transform for whole images (lcms optimizes 16-bit transforms into one
/// precomputed table: ~80 ns a pixel here against ~450 ns for float; mean difference from the
/// float transform 0.3/255, up to ~19/255 in a few cells at the sRGB gamut's edge). Null on
/// failure, with the reason in `context.takeError()`.
TransformHandle createCmykToRgb16(LcmsContext& context, cmsHPROFILE cmyk, cmsHPROFILE rgb);

} // namespace tessera::render::detail
