#include "tessera/render/renderer.h"

#include <cstring>

namespace tessera::render {
namespace {

/// Draws nothing and always succeeds (after clearing), so server tests can run with no GL and
/// no rasterizer (Blend2D's NullContext, Filament's NoopDriver).
class NullRenderer final : public Renderer {
public:
    const char* name() const override { return "null"; }
    BackendKind kind() const override { return BackendKind::kNull; }
    Capabilities capabilities() const override {
        Capabilities caps;
        caps.commands.set();
        caps.nchannel = true;
        return caps;
    }
    Status supports(const dl::DisplayList&, const RenderOptions&) const override {
        return Status::ok();
    }
    Status render(const dl::DisplayList& list, const RenderTarget& target,
                  const RenderOptions& options) override {
        TESSERA_RETURN_IF_ERROR(validateOptions(options, target, dl::Limits{}.maxOutputPixels));
        (void)list;
        for (uint32_t y = 0; y < target.height; ++y)
            std::memset(target.row(y), 0, target.width * target.bytesPerPixel());
        return Status::ok();
    }
};

} // namespace

std::unique_ptr<Renderer> createNullRenderer() { return std::make_unique<NullRenderer>(); }

} // namespace tessera::render
