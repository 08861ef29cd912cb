#include "tessera/cpu/cpu_renderer.h"

#include "tessera/cpu/pattern_painter.h"
#include "tessera/render/stroke.h"
#include "tessera/scene/prepared_scene.h"
#include "tessera/scene/thread_pool.h"
#include "tile_renderer.h"

#include <algorithm>
#include <thread>

namespace tessera::cpu {
namespace {

using scene::ThreadPool;

class CpuRenderer final : public render::Renderer {
  public:
    explicit CpuRenderer(uint32_t threads)
        : mPool(threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads),
          mTiles(mPool.threadCount()), mPatterns(mPool, mStrokers) {}

    const char* name() const override { return "cpu"; }
    render::BackendKind kind() const override { return render::BackendKind::kCpu; }

    render::Capabilities capabilities() const override {
        render::Capabilities caps;
        caps.commands = scene::drawnCommands();
        caps.rgba8 = true;
        caps.nchannel = true;
        return caps;
    }

    Status supports(const dl::DisplayList& list, const render::RenderOptions&) const override {
        return scene::checkSupported(list, render::BackendKind::kCpu, true);
    }

    Result<std::shared_ptr<const render::PreparedList>>
    prepare(const dl::DisplayList& list, const render::RenderOptions& options,
            const render::PixelLayout& layout) override {
        TESSERA_RETURN_IF_ERROR(render::validateGeometryOptions(options));
        auto geometry = SceneGeometry::build(list, options, layout, mPool, mStrokers,
                                             render::BackendKind::kCpu, &mPatterns);
        if (!geometry) return geometry.status();
        return std::shared_ptr<const render::PreparedList>(std::move(geometry).value());
    }

    Status render(const dl::DisplayList& list, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        TESSERA_RETURN_IF_ERROR(render::validateOptions(options, target));
        const render::PixelLayout layout = render::PixelLayout::of(target);
        const SceneGeometry* geometry = nullptr;
        if (options.prepared != nullptr) {
            geometry = dynamic_cast<const SceneGeometry*>(options.prepared);
            if (geometry == nullptr || !geometry->matches(list, options, layout))
                return {
                    ErrorCode::kInvalidArgument,
                    "RenderOptions::prepared was not prepared by the cpu backend for this list, "
                    "transform, tolerance, output profile and pixel layout"};
        } else {
            // Rendering the same list with the same transform again (a document region by
            // region) reuses the last geometry.
            if (mLast == nullptr || !mLast->matches(list, options, layout)) {
                mLast.reset();
                auto built = SceneGeometry::build(list, options, layout, mPool, mStrokers,
                                                  render::BackendKind::kCpu, &mPatterns);
                if (!built) return built.status();
                mLast = std::move(built).value();
            }
            geometry = mLast.get();
        }
        const render::PixelRect region =
            options.region.isEmpty() ? render::PixelRect{0, 0, options.width, options.height}
                                     : options.region;
        mScene.prepare(*geometry, region, options.tileSize);
        const uint32_t tiles = mScene.tileColumns() * mScene.tileRows();
        std::atomic<bool> cancelled = false;
        // Tiles drawn by several threads at once.
        const bool shared = mPool.threadsFor(options.threads) > 1 && tiles > 1;
        mPool.parallelFor(tiles, options.threads, [&](uint32_t tile, uint32_t thread) {
            if (options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) {
                cancelled = true;
                return;
            }
            mTiles[thread].render(mScene, tile, target, options.tileSize, options.antialias,
                                  nullptr, shared);
        });
        if (cancelled) return {ErrorCode::kCancelled, "render cancelled"};
        return Status::ok();
    }

  private:
    ThreadPool mPool;
    std::vector<TileRenderer> mTiles;                        ///< one per pool thread
    std::vector<std::unique_ptr<render::Stroker>> mStrokers; ///< one per pool thread
    CpuPatternPainter mPatterns;                ///< renders pattern cells with mPool and mStrokers
    std::shared_ptr<const SceneGeometry> mLast; ///< what render() built last without `prepared`
    PreparedScene mScene;
};

} // namespace

std::unique_ptr<render::Renderer> createCpuRenderer(uint32_t threads) {
    return std::make_unique<CpuRenderer>(threads);
}

} // namespace tessera::cpu
