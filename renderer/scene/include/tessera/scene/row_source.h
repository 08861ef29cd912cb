#pragma once
/// \file
/// A paint whose color varies per pixel (shadings, images): it fills a run of working pixels.

#include <cstdint>

namespace tessera::scene {

class RowSource {
  public:
    virtual ~RowSource() = default;
    /// Working pixels (premultiplied; NChannel complemented) of the `count` pixels of device row
    /// `y` from device column `x` (pixel centres at +0.5) into `out`. Pixels it does not paint
    /// are transparent (all zero).
    virtual void shadeRow(float x, float y, uint32_t count, uint8_t* out) const = 0;
    /// The memory it holds (tables, texels, cells), bytes: for SceneGeometry::bytes().
    virtual uint64_t bytes() const = 0;
};

} // namespace tessera::scene
