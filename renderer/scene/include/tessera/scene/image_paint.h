#pragma once
/// \file
/// Images and stencil masks on the CPU backend (PDF 32000-1:2008 §8.9, §8.9.6.2). The image's
/// rows come from render::decodeImage (any bit depth, Decode arrays, PNG/JPEG/TIFF files, the
/// soft mask multiplied into alpha, §11.6.5.3) and are converted into the output once, when the
/// job is prepared, into a texture of working pixels
/// (premultiplied; NChannel complemented), reduced by a box filter to the power-of-two level
/// nearest above the device resolution when it is drawn smaller than half size. Sampling at
/// each device pixel centre: nearest when magnified without /Interpolate (PDF shows image
/// pixels as squares), bicubic (Catmull-Rom) when magnified with /Interpolate, bilinear when
/// minified. The unit square's outline, rasterized with coverage, antialiases the edges.

#include "tessera/dl/display_list.h"
#include "tessera/render/color_manager.h"
#include "tessera/render/image_decode.h"
#include "tessera/render/render_target.h"
#include "tessera/scene/row_source.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace tessera::scene {

class ImagePaint final : public RowSource {
  public:
    enum class Filter : uint8_t { kNearest, kBilinear, kBicubic };

    /// `imageToDevice` maps the unit square (image space) to device pixels; `alpha` is the
    /// paint's constant opacity. For a stencil mask (`image.isMask`), `maskColor` is the working
    /// pixel of the paint color (its alpha included) and the mask says where it paints.
    /// Errors: kInvalidArgument for a degenerate transform or a file that does not decode;
    /// decodeImage's others (checked against list.limits()).
    static Result<std::unique_ptr<ImagePaint>>
    build(const dl::DisplayList& list, const dl::Image& image, const dl::Affine& imageToDevice,
          float alpha, const uint8_t* maskColor, const render::ColorConverter& converter,
          render::PixelFormat format, uint32_t pixelBytes);

    void shadeRow(float x, float y, uint32_t count, uint8_t* out) const override;
    uint64_t bytes() const override {
        return sizeof(*this) + mTexels.capacity() + mMaskColor.capacity();
    }

    Filter filter() const { return mFilter; }
    uint32_t textureWidth() const { return mWidth; }
    uint32_t textureHeight() const { return mHeight; }
    // What shadeRow() samples, for the GPU backend's textures (the same texels, the same math):
    bool isMask() const { return mIsMask; }
    /// Working pixels (pixelBytes() each), or one byte per texel for a mask; rows of
    /// textureWidth(), textureHeight() rows.
    const std::vector<uint8_t>& texels() const { return mTexels; }
    uint32_t pixelBytes() const { return mPixelBytes; }
    /// A mask's paint color as one working pixel.
    const std::vector<uint8_t>& maskColor() const { return mMaskColor; }
    /// Device → texel coordinates (texel centres at +0.5).
    const dl::Affine& deviceToTexel() const { return mDeviceToTexel; }

  private:
    /// Fills mTexels from the decoded rows, box-filtered by `factor` (texture size set).
    Status reduceMask(render::DecodedImage& decoded, uint32_t factor);
    Status reduceColor(render::DecodedImage& decoded, uint32_t space, uint32_t factor, float alpha,
                       const render::ColorConverter& converter);
    template <typename T> void shadeRowAs(float x, float y, uint32_t count, uint8_t* out) const;

    uint32_t mWidth = 0, mHeight = 0; ///< texture size (after reduction)
    uint32_t mSamples = 4;            ///< per texel: channels, or 1 for a mask
    uint32_t mPixelBytes = 4;
    render::PixelFormat mFormat = render::PixelFormat::kRgba8Premultiplied;
    bool mIsMask = false;
    std::vector<uint8_t> mTexels;    ///< working pixels, or mask bytes (255 = paint)
    std::vector<uint8_t> mMaskColor; ///< the paint color's working pixel (masks)
    dl::Affine mDeviceToTexel;       ///< device → texel coordinates (texel centres at +0.5)
    Filter mFilter = Filter::kNearest;
};

} // namespace tessera::scene
