#pragma once
/// \file
/// Shading paints of the CPU backend (PDF 32000-1:2008 §8.7.4.5): function-based (type 1),
/// axial (type 2) and radial (type 3) shadings, evaluated per pixel centre in shading space.
/// Colors are computed in the shading's own color space by its function, converted into the
/// output once per table entry when the job is prepared (ColorConverter), and stored as working
/// pixels (premultiplied; NChannel complemented): a 1-D table over t for axial and radial, a
/// 2-D table over the domain for function-based shadings.

#include "tessera/dl/display_list.h"
#include "tessera/render/color_manager.h"
#include "tessera/render/renderer.h"
#include "tessera/scene/row_source.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tessera::scene {

class ShadingPaint final : public RowSource {
  public:
    /// `paint` is a kShading paint of `list`; `pageToDevice` the render's transform;
    /// `pixelBytes` the working pixel size (RGBA8: 4; NChannel: channels × 1 or 2).
    /// Errors: kUnsupported for mesh shadings (types 4–7, issue #6).
    static Result<ShadingPaint> build(const dl::DisplayList& list, const dl::Paint& paint,
                                      const dl::Affine& pageToDevice,
                                      const render::ColorConverter& converter,
                                      render::PixelFormat format, uint32_t pixelBytes);

    /// Working pixels of the `count` pixels of device row `y` starting at device column `x`
    /// (centres at +0.5) into `out` (count × pixelBytes bytes). Pixels the shading does not
    /// paint (outside its domain without Extend, outside its BBox) are transparent.
    void shadeRow(float x, float y, uint32_t count, uint8_t* out) const override;
    uint64_t bytes() const override { return sizeof(*this) + mTable.capacity(); }

    /// Device-space bounds of what it paints (its BBox, else unbounded: empty = none known).
    const dl::Rect& deviceBounds() const { return mDeviceBounds; }

    enum class Kind : uint8_t { kFunction, kAxial, kRadial };
    // What shadeRow() evaluates, for the GPU backend's shader (the same table, the same math):
    Kind kind() const { return mKind; }
    const dl::Affine& deviceToShading() const { return mDeviceToShading; }
    const std::array<float, 6>& coords() const { return mCoords; }
    const std::array<bool, 2>& extend() const { return mExtend; }
    bool hasBBox() const { return mHasBBox; }
    const dl::Rect& bbox() const { return mBBox; }
    const dl::Affine& shadingToDomain() const { return mShadingToDomain; }
    const std::array<float, 4>& domain() const { return mDomain; }
    /// Entries per side (function: tableSize² entries) or in all (axial, radial).
    uint32_t tableSize() const { return mTableSize; }
    /// Working pixels (pixelBytes() each), row by row for function shadings.
    const std::vector<uint8_t>& table() const { return mTable; }
    uint32_t pixelBytes() const { return mPixelBytes; }

  private:
    /// Table entry for parameter position `u` in [0, 1] (axial/radial), or none.
    const uint8_t* entry1d(float s) const;
    /// s of the radial shading at shading-space point (px, py) (§8.7.4.5.4), or NaN when no
    /// circle of the allowed range passes through it.
    float radialS(float px, float py) const;

    Kind mKind = Kind::kAxial;
    uint32_t mPixelBytes = 4;
    bool mWide = false; ///< 16-bit samples
    dl::Affine mDeviceToShading;
    std::array<float, 6> mCoords = {};
    std::array<bool, 2> mExtend = {false, false};
    bool mHasBBox = false;
    dl::Rect mBBox = {};         ///< shading space
    dl::Rect mDeviceBounds = {}; ///< device space; empty = unbounded
    // Function-based: shading space → domain space, the domain, and a size × size table.
    dl::Affine mShadingToDomain;
    std::array<float, 4> mDomain = {0, 1, 0, 1};
    uint32_t mTableSize = 0;     ///< entries per side (function) or in all (axial/radial)
    std::vector<uint8_t> mTable; ///< working pixels
};

} // namespace tessera::scene
