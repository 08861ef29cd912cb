#include "render_call.h"

#include "tessera/imageio/image_io.h"

#include <cstring>
#include <memory>

namespace tessera::server {
namespace {

/// What a job's callbacks share. Tiles partition the output, so concurrent onTile calls write
/// disjoint bytes of `image` and need no lock; onComplete runs after every onTile returned.
struct RenderState {
    render::RgbaImage image;
    RenderDone done;
    PostWork postWork;
};

void copyTile(render::RgbaImage& image, const TileResult& tile) {
    const render::PixelRect& r = tile.rect;
    if (tile.format != render::PixelFormat::kRgba8Premultiplied || r.x < 0 || r.y < 0 ||
        uint64_t(r.x) + r.width > image.width() || uint64_t(r.y) + r.height > image.height() ||
        tile.pixels.size() < tile.strideBytes * r.height)
        return; // not the plan we made: planJob() below is what submit() plans too
    for (uint32_t y = 0; y < r.height; ++y)
        std::memcpy(image.data() + ((size_t(r.y) + y) * image.width() + size_t(r.x)) * 4,
                    tile.pixels.data() + y * tile.strideBytes, size_t(r.width) * 4);
}

void finish(const std::shared_ptr<RenderState>& state, JobCompletion&& completion) {
    if (!completion.status.isOk()) {
        state->done({completion.status, completion.retryAfterMs, {}});
        return;
    }
    const bool posted = state->postWork([state] {
        auto png = imageio::encodePng(state->image);
        if (!png)
            state->done({png.status(), 0, {}});
        else
            state->done({Status::ok(), 0, std::move(png).value()});
    });
    if (!posted) state->done({{ErrorCode::kUnavailable, "the ops server is stopping"}, 0, {}});
}

} // namespace

JobId startRender(Scheduler& scheduler, SessionId session, const wire::JobParams& params,
                  dl::DisplayList list, Clock::time_point receivedAt, RenderDone done,
                  PostWork postWork, ListReuse reuse) {
    // Planned here as well as in submit() so that the image exists before the first tile
    // arrives (tiles may come before submit() returns). The default limits only size the
    // image; submit() checks the scheduler's own.
    auto plan = planJob(params, list);
    if (!plan) {
        done({plan.status(), 0, {}});
        return 0;
    }
    auto state = std::make_shared<RenderState>(RenderState{
        render::RgbaImage(plan->width, plan->height), std::move(done), std::move(postWork)});
    JobCallbacks callbacks;
    callbacks.onTile = [state](TileResult&& tile) { copyTile(state->image, tile); };
    callbacks.onComplete = [state](JobCompletion&& completion) {
        finish(state, std::move(completion));
    };
    SubmitOutcome outcome =
        scheduler.submit(session, params, std::move(list), std::move(callbacks), receivedAt, reuse);
    if (!outcome.status.isOk()) {
        state->done({outcome.status, outcome.retryAfterMs, {}});
        return 0;
    }
    return outcome.job;
}

} // namespace tessera::server
