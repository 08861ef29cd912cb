#pragma once
/// \file
/// Display spaces for RGB output: the final rendered sRGB pixels converted into a display space
/// a job names, through OpenColorIO (paper §5: the conversion happens on the final result, not
/// per paint).
///
/// The color spaces come from the active OpenColorIO config: the one in
/// renderer/common/ocio/config.ocio, embedded into the library at build time ("sRGB",
/// "Linear sRGB", "Display P3", "Rec.709"), or the config file the environment variable
/// TESSERA_OCIO_CONFIG names. The variable is read on each displaySpaceNames() and
/// DisplayTransform::create() call; when its value changes, the config is loaded again and the
/// transforms made from the previous config are dropped from the cache (transforms callers hold
/// stay valid). A config file must define a color space named "sRGB", the rendering space.
///
/// No OpenColorIO type or exception crosses this header: the adapter catches them into Status.

#include "tessera/dl/status.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tessera::render {

/// The name of the space Tessera renders RGB in, and the source of every DisplayTransform.
inline constexpr const char* kRenderingSpaceName = "sRGB";

/// The names of the active config's color spaces (active, non-data ones), in config order: the
/// names DisplayTransform::create() accepts. Empty when the config named by
/// TESSERA_OCIO_CONFIG cannot be loaded (create() then says why). Thread-safe.
std::vector<std::string> displaySpaceNames();

/// The conversion of premultiplied RGBA8 pixels from the rendering space (kRenderingSpaceName)
/// into one display space. Immutable once made; apply() is const and thread-safe (it keeps its
/// scratch on the caller's stack and heap; OpenColorIO's CPU processors are documented as safe to
/// apply from several threads at once).
class DisplayTransform {
  public:
    /// The transform from the rendering space to the color space `name` (an exact name from
    /// displaySpaceNames()). Transforms are cached process-wide per config and name, so only the
    /// first create() for a name builds OpenColorIO's processor; later ones cost a map lookup
    /// under a mutex. Thread-safe.
    /// Errors: kInvalidArgument when `name` is not a color space of the active config (the
    /// message lists the known ones) or the config has no "sRGB"; kIo when the file
    /// TESSERA_OCIO_CONFIG names cannot be read; kParse when it is not a valid OpenColorIO config;
    /// kInternal when OpenColorIO cannot build the processor.
    static Result<std::shared_ptr<const DisplayTransform>> create(const std::string& name);

    ~DisplayTransform();
    DisplayTransform(const DisplayTransform&) = delete;
    DisplayTransform& operator=(const DisplayTransform&) = delete;

    /// The display space's name, as passed to create().
    const std::string& name() const { return mName; }

    /// True when the conversion changes nothing (the rendering space itself, or a config whose
    /// transform OpenColorIO reduces to a no-op): apply() returns at once.
    bool isIdentity() const { return mImpl == nullptr; }

    /// Converts `pixels` consecutive pixels in place: 4 bytes each R, G, B, A, color premultiplied
    /// by alpha (PixelFormat::kRgba8Premultiplied). Each pixel is un-premultiplied, converted in
    /// 32-bit float by OpenColorIO, clamped to [0, 1], multiplied by alpha again and rounded to
    /// nearest; alpha is unchanged, and a pixel with alpha 0 is left as it is. The result is valid
    /// premultiplied (each color byte <= alpha). Repeated input pixels reuse the result of their
    /// first conversion within the call (exact: the same input gives the same output), so flat
    /// areas cost a table lookup. Thread-safe; several threads may convert disjoint pixels at
    /// once with one transform.
    void apply(uint8_t* rgbaPremultiplied, size_t pixels) const;

  private:
    struct Impl;
    DisplayTransform(std::string name, std::unique_ptr<const Impl> impl);

    std::string mName;
    std::unique_ptr<const Impl> mImpl; ///< null for an identity transform
};

} // namespace tessera::render
