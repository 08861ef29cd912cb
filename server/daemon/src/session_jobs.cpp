// Session: SubmitJob and the scheduler's callbacks (PROTOCOL.md §3).

#include "daemon_log.h"
#include "session.h"
#include "tessera/wire/tile.h"

#include <boost/asio/post.hpp>
#include <utility>

namespace tessera::server {
namespace asio = boost::asio;

bool Session::handleSubmit(wire::Frame& frame) {
    const uint64_t r = frame.header.requestId;
    const Clock::time_point receivedAt = Clock::now();
    if (mContext.draining.load()) {
        sendError(r, wire::Error{ErrorCode::kUnavailable, "tesserad is draining", dl::kNone,
                                 /*retryable=*/true, 0});
        return true;
    }
    if (mJobs.count(r) != 0) {
        sendError(r, wire::Error{ErrorCode::kInvalidArgument,
                                 "request id " + std::to_string(r) + " names a live job"});
        return true;
    }
    Result<wire::SubmitJob> decoded = wire::decodeSubmitJob(frame.payload, mContext.decodeLimits,
                                                            &mContext.resources, &mContext.lists);
    frame.payload = {}; // the decoded list holds its own copy; free the frame now
    if (!decoded.isOk()) {
        // A payload that is not a SubmitJob table breaks the protocol; bad content does not.
        if (decoded.status().code() == ErrorCode::kProtocol) {
            return protocolError(r, decoded.status());
        }
        LogEvent(spdlog::level::info, "job refused")
            .field("session", mId)
            .field("request", r)
            .field("code", errorCodeName(decoded.status().code()))
            .field("error", decoded.status().message())
            .emit();
        sendError(r, wire::errorFromStatus(decoded.status()));
        return true;
    }
    auto job = std::make_shared<SessionJob>();
    job->requestId = r;
    job->version = mVersion;
    // Only a list the list cache keeps can come back in a later job: only its geometry is
    // worth keeping.
    SubmitOutcome outcome = mContext.scheduler.submit(
        mId, decoded->params, decoded->displayList, callbacksFor(job), receivedAt,
        decoded->listKept ? ListReuse::kShared : ListReuse::kThisJobOnly);
    if (!outcome.status.isOk()) {
        answerRefusal(r, outcome);
        return true;
    }
    // Callbacks post to this strand, so nothing they send can overtake this Progress.
    job->job = outcome.job;
    mJobs.emplace(r, job);
    sendMessage(wire::Progress{0, outcome.plan.tileCount()}, r);
    LogEvent(spdlog::level::debug, "job accepted")
        .field("session", mId)
        .field("request", r)
        .field("job", outcome.job)
        .field("tiles", outcome.plan.tileCount())
        .emit();
    return true;
}

void Session::answerRefusal(uint64_t requestId, const SubmitOutcome& outcome) {
    const Status& status = outcome.status;
    switch (status.code()) {
    case ErrorCode::kBusy: sendMessage(wire::Busy{outcome.retryAfterMs}, requestId); return;
    case ErrorCode::kUnavailable:
        sendError(requestId, wire::errorFromStatus(status, true, outcome.retryAfterMs));
        return;
    default: sendError(requestId, wire::errorFromStatus(status)); return;
    }
}

JobCallbacks Session::callbacksFor(const std::shared_ptr<SessionJob>& job) {
    // Weak: a closed session's jobs are cancelled, and their last callbacks find nobody.
    std::weak_ptr<Session> weak = weak_from_this();
    JobCallbacks callbacks;
    callbacks.onTile = [weak, job](TileResult&& tile) {
        if (auto self = weak.lock()) self->onTile(job, std::move(tile));
    };
    callbacks.onComplete = [weak, job](JobCompletion&& completion) {
        if (auto self = weak.lock()) self->onComplete(job, std::move(completion));
    };
    return callbacks;
}

bool Session::reserveReplyBytes(uint64_t bytes) {
    uint64_t current = mQueuedBytes.load(std::memory_order_relaxed);
    for (;;) {
        // An empty queue takes any one tile, so a tile larger than the bound still goes out.
        if (current != 0 && current + bytes > mContext.tuning.maxQueuedReplyBytes) return false;
        if (mQueuedBytes.compare_exchange_weak(current, current + bytes,
                                               std::memory_order_relaxed)) {
            return true;
        }
    }
}

/// Runs on a worker thread: encodes the frames, reserves their bytes and posts them.
void Session::onTile(const std::shared_ptr<SessionJob>& job, TileResult&& tile) {
    if (job->overflowed.load()) return;
    wire::TileHeader header;
    header.jobId = job->requestId;
    header.tileIndex = tile.tile;
    header.rect = tile.rect;
    header.format = tile.format;
    header.channels =
        tile.rect.width == 0
            ? 4
            : uint32_t(tile.strideBytes / tile.rect.width / render::bytesPerChannel(tile.format));
    header.backend = tile.backendName;
    header.strideBytes = tile.strideBytes;
    Result<std::vector<uint8_t>> prefix =
        wire::encodeTileFramePrefix(header, job->requestId, {}, job->version);
    Result<std::vector<uint8_t>> progress = wire::encodeMessageFrame(
        wire::Progress{tile.tilesDone, tile.tilesTotal}, job->requestId, {}, job->version);
    const bool encoded = prefix.isOk() && progress.isOk();
    const uint64_t bytes = encoded ? prefix->size() + tile.pixels.size() + progress->size() : 0;
    auto self = shared_from_this();
    if (!encoded || !reserveReplyBytes(bytes)) {
        job->overflowed = true; // JobDone then says why (onComplete)
        asio::post(mSocket.get_executor(),
                   [self, job] { (void)self->mContext.scheduler.cancel(self->mId, job->job); });
        return;
    }
    job->tilesSent.fetch_add(1);
    bool post = false;
    {
        std::lock_guard<std::mutex> lock(mOutboxMutex);
        mOutbox.push_back(OutFrame{std::move(prefix).value(), std::move(tile.pixels)});
        mOutbox.push_back(OutFrame{std::move(progress).value(), {}});
        post = !std::exchange(mOutboxPosted, true);
    }
    // Strand order keeps the job's Progress {0, total} (queued by handleSubmit) ahead of its
    // tiles, and its JobDone (posted by onComplete, after the last onTile) behind them.
    if (post) asio::post(mSocket.get_executor(), [self] { self->drainOutbox(); });
}

void Session::drainOutbox() {
    std::vector<OutFrame> frames;
    {
        std::lock_guard<std::mutex> lock(mOutboxMutex);
        frames.swap(mOutbox);
        mOutboxPosted = false;
    }
    for (OutFrame& frame : frames)
        queueFrame(std::move(frame));
    writeNext();
}

/// Runs on a scheduler thread, after the job's last onTile returned.
void Session::onComplete(const std::shared_ptr<SessionJob>& job, JobCompletion&& completion) {
    auto self = shared_from_this();
    asio::post(mSocket.get_executor(), [self, job, completion = std::move(completion)] {
        self->mJobs.erase(job->requestId);
        wire::JobDone done{completion.status.code(), completion.status.message(),
                           job->tilesSent.load()};
        if (job->overflowed.load()) {
            done.code = ErrorCode::kLimitExceeded;
            done.message = "replies over " +
                           std::to_string(self->mContext.tuning.maxQueuedReplyBytes >> 20) +
                           " MiB queued for this connection: the client reads too slowly";
        }
        self->sendMessage(done, job->requestId);
        LogEvent(done.code == ErrorCode::kOk ? spdlog::level::debug : spdlog::level::info,
                 "job done")
            .field("session", self->mId)
            .field("request", job->requestId)
            .field("job", job->job)
            .field("code", errorCodeName(done.code))
            .field("tiles", done.tiles)
            .emit();
    });
}

} // namespace tessera::server
