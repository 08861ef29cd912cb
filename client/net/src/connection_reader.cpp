// The reader thread: receives frames and routes each to the request it answers
// (PROTOCOL.md §3-§7). Handlers run here, outside mMutex, so they may call cancel().

#include "pending_request.h"

#include <algorithm>

namespace tessera::client {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Status protocolError(const std::string& peer, const std::string& what) {
    return {ErrorCode::kProtocol, peer + ": " + what};
}

bool isJobAnswer(wire::MessageType type) {
    using wire::MessageType;
    return type == MessageType::kTile || type == MessageType::kProgress ||
           type == MessageType::kJobDone || type == MessageType::kBusy ||
           type == MessageType::kError || type == MessageType::kUploadAck ||
           type == MessageType::kPong;
}

/// A refusal or failure as the job's result.
void refuse(JobResult& result, Status status, bool retryable, uint32_t retryAfterMs) {
    result.status = std::move(status);
    result.retryable = retryable;
    result.retryAfterMs = retryAfterMs;
}

} // namespace

void Connection::readLoop() {
    std::vector<uint8_t> buffer(256 * 1024);
    Status failure;
    while (failure.isOk()) {
        auto got = mStream.receive(buffer, -1);
        if (!got) {
            failure = {ErrorCode::kIo, mPeerName + ": " + got.status().message()};
            break;
        }
        if (*got == 0) {
            failure =
                isDraining()
                    ? Status(ErrorCode::kUnavailable,
                             mPeerName + " closed the connection while draining; retry elsewhere")
                    : Status(ErrorCode::kIo, mPeerName + " closed the connection");
            break;
        }
        mFrames.append(std::span<const uint8_t>(buffer.data(), *got));
        for (;;) {
            auto frame = mFrames.next();
            if (!frame) failure = protocolError(mPeerName, frame.status().message());
            if (!frame || !frame->has_value()) break;
            failure = dispatch(**frame);
            if (!failure.isOk()) break;
        }
    }
    mStream.shutdownBoth();
    failAll(failure);
}

void Connection::failAll(const Status& status) {
    std::lock_guard lock(mMutex);
    mFailure = status;
    for (auto& [id, pending] : mPending) {
        if (pending->done) continue;
        pending->done = true;
        pending->failure = status;
    }
    mAnswered.notify_all();
}

void Connection::finish(Pending& pending) {
    pending.result.totalMs = millisecondsSince(pending.start);
    std::lock_guard lock(mMutex);
    pending.done = true;
    mAnswered.notify_all();
}

void Connection::answerPing(const wire::Frame& frame) {
    auto ping = wire::decodePing(frame.payload);
    if (!ping) return;
    auto pong = wire::encodeMessageFrame(wire::Pong{ping->nonce}, frame.header.requestId, {},
                                         mWelcome.version);
    if (pong) (void)sendFrame(*pong);
}

Status Connection::dispatch(const wire::Frame& frame) {
    const wire::MessageType type = frame.header.messageType();
    if (type == wire::MessageType::kPing) {
        answerPing(frame);
        return Status::ok();
    }
    if (type == wire::MessageType::kDrain) {
        mDraining.store(true);
        return Status::ok();
    }
    if (!isJobAnswer(type))
        return protocolError(mPeerName, std::string("unexpected ") + wire::messageTypeName(type));
    if (type == wire::MessageType::kError && frame.header.requestId == 0) {
        // An Error with r = 0 is about the connection itself; the server closes after it.
        auto error = wire::decodeError(frame.payload);
        if (!error) return protocolError(mPeerName, "bad Error: " + error.status().message());
        const Status status = wire::statusFromError(*error);
        return {status.code(), mPeerName + ": " + status.message()};
    }
    std::shared_ptr<Pending> pending;
    {
        std::lock_guard lock(mMutex);
        auto found = mPending.find(frame.header.requestId);
        if (found != mPending.end() && !found->second->done) pending = found->second;
    }
    // Answers to requests given up on (timed out) are dropped.
    if (!pending) return Status::ok();
    if (pending->kind != wire::MessageType::kSubmitJob) {
        pending->answer = frame;
        finish(*pending);
        return Status::ok();
    }
    return dispatchJobFrame(frame, *pending);
}

Status Connection::dispatchJobFrame(const wire::Frame& frame, Pending& pending) {
    JobResult& result = pending.result;
    switch (frame.header.messageType()) {
    case wire::MessageType::kTile: return onTile(frame, pending);
    case wire::MessageType::kProgress: {
        auto progress = wire::decodeProgress(frame.payload);
        if (!progress)
            return protocolError(mPeerName, "bad Progress: " + progress.status().message());
        if (!result.accepted) {
            result.accepted = true;
            result.totalTiles = progress->total;
            if (pending.handlers.onAccepted) pending.handlers.onAccepted(progress->total);
        }
        if (pending.handlers.onProgress &&
            !pending.handlers.onProgress(progress->done, progress->total))
            (void)cancel(pending.requestId);
        return Status::ok();
    }
    case wire::MessageType::kJobDone: {
        auto done = wire::decodeJobDone(frame.payload);
        if (!done) return protocolError(mPeerName, "bad JobDone: " + done.status().message());
        if (done->code != ErrorCode::kOk)
            refuse(result, Status(done->code, done->message), done->code == ErrorCode::kUnavailable,
                   0);
        finish(pending);
        return Status::ok();
    }
    case wire::MessageType::kBusy: {
        auto busy = wire::decodeBusy(frame.payload);
        if (!busy) return protocolError(mPeerName, "bad Busy: " + busy.status().message());
        refuse(result,
               Status(ErrorCode::kBusy, mPeerName + " is busy; retry after " +
                                            std::to_string(busy->retryAfterMs) + " ms"),
               true, busy->retryAfterMs);
        finish(pending);
        return Status::ok();
    }
    case wire::MessageType::kError: {
        auto error = wire::decodeError(frame.payload);
        if (!error) return protocolError(mPeerName, "bad Error: " + error.status().message());
        refuse(result, wire::statusFromError(*error),
               error->retryable || error->code == ErrorCode::kUnavailable, error->retryAfterMs);
        result.commandIndex = error->commandIndex;
        finish(pending);
        return Status::ok();
    }
    default:
        return protocolError(mPeerName, std::string("unexpected ") +
                                            wire::messageTypeName(frame.header.messageType()) +
                                            " for a job");
    }
}

Status Connection::onTile(const wire::Frame& frame, Pending& pending) {
    auto tile = wire::decodeTile(frame.payload);
    if (!tile) return protocolError(mPeerName, "bad Tile: " + tile.status().message());
    if (tile->header.jobId != frame.header.requestId)
        return protocolError(mPeerName, "Tile of job " + std::to_string(tile->header.jobId) +
                                            " in a frame of request " +
                                            std::to_string(frame.header.requestId));
    JobResult& result = pending.result;
    if (result.tiles++ == 0) result.firstTileMs = millisecondsSince(pending.start);
    auto& used = result.backendsUsed;
    if (std::find(used.begin(), used.end(), tile->header.backend) == used.end())
        used.push_back(tile->header.backend);
    if (pending.handlers.onTile) pending.handlers.onTile(*tile);
    return Status::ok();
}

} // namespace tessera::client
