#include "tessera/cpu/cpu_renderer.h"

#include "prepared_scene.h"
#include "thread_pool.h"
#include "tile_renderer.h"

#include <algorithm>
#include <thread>

namespace tessera::cpu {
namespace {

class CpuRenderer final : public render::Renderer {
public:
    explicit CpuRenderer(uint32_t threads)
        : mPool(threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads),
          mTiles(mPool.threadCount()) {}

    const char* name() const override { return "cpu"; }
    render::BackendKind kind() const override { return render::BackendKind::kCpu; }

    render::Capabilities capabilities() const override {
        render::Capabilities caps;
        using dl::CommandTag;
        for (CommandTag t : {CommandTag::kFillPath, CommandTag::kStrokePath, CommandTag::kPushClipPath,
                             CommandTag::kPushClipStroke, CommandTag::kPopClip,
                             CommandTag::kBeginGroup, CommandTag::kEndGroup})
            caps.commands.set(size_t(t));
        caps.rgba8 = true;
        return caps;
    }

    Status supports(const dl::DisplayList& list, const render::RenderOptions&) const override {
        return checkSupported(list);
    }

    Status render(const dl::DisplayList& list, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        TESSERA_RETURN_IF_ERROR(render::validateOptions(options, target));
        if (target.format != render::PixelFormat::kRgba8Premultiplied)
            return {ErrorCode::kUnsupported, "the cpu backend renders RGBA8 only yet (NChannel: TODO(#4))"};
        const render::PixelRect region =
            options.region.isEmpty() ? render::PixelRect{0, 0, options.width, options.height} : options.region;
        TESSERA_RETURN_IF_ERROR(mScene.prepare(list, options, region, mPool, options.threads));
        const uint32_t tiles = mScene.tileColumns() * mScene.tileRows();
        std::atomic<bool> cancelled = false;
        mPool.parallelFor(tiles, options.threads, [&](uint32_t tile, uint32_t thread) {
            if (options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) {
                cancelled = true;
                return;
            }
            mTiles[thread].render(mScene, tile, target, options.tileSize, options.antialias);
        });
        if (cancelled) return {ErrorCode::kCancelled, "render cancelled"};
        return Status::ok();
    }

private:
    ThreadPool mPool;
    std::vector<TileRenderer> mTiles; ///< one per pool thread
    PreparedScene mScene;
};

} // namespace

std::unique_ptr<render::Renderer> createCpuRenderer(uint32_t threads) {
    return std::make_unique<CpuRenderer>(threads);
}

} // namespace tessera::cpu
