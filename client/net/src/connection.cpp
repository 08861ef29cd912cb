// Routing of the server's frames to the requests they answer (PROTOCOL.md §2-§7). The reader
// thread alone decodes frames and runs handlers; waiters sleep on mAnswered until their
// Pending is done.

#include "pending_request.h"

#include <algorithm>
#include <chrono>
#include <optional>

namespace tessera::client {

using Clock = std::chrono::steady_clock;

namespace {

double millisecondsSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Status protocolError(const std::string& peer, const std::string& what) {
    return {ErrorCode::kProtocol, peer + ": " + what};
}

} // namespace

Result<EncodedJob> encodeJob(const wire::JobParams& params, const dl::DisplayList& list,
                             std::vector<wire::ResourceRef> resources, uint16_t version) {
    wire::SubmitJob job{params, list, std::move(resources)};
    auto payload = wire::encode(job, version);
    if (!payload) return payload.status();
    return EncodedJob{std::make_shared<const std::vector<uint8_t>>(std::move(payload).value()),
                      version};
}

Connection::Connection(SocketStream stream, wire::FrameReader frames, wire::Welcome welcome,
                       std::string peerName, uint32_t timeoutMs)
    : mStream(std::move(stream)), mFrames(std::move(frames)), mWelcome(std::move(welcome)),
      mTimeoutMs(timeoutMs), mPeerName(std::move(peerName)) {
    mReader = std::thread([this] { readLoop(); });
}

Connection::~Connection() {
    mStream.shutdownBoth();
    if (mReader.joinable()) mReader.join();
}

Status Connection::health() const {
    std::lock_guard lock(mMutex);
    return mFailure;
}

Status Connection::sendFrame(std::span<const uint8_t> frame, std::span<const uint8_t> tail) {
    std::lock_guard lock(mSendMutex);
    Status sent = mStream.sendAll(frame, tail);
    if (!sent) return {ErrorCode::kIo, mPeerName + ": " + sent.message()};
    return Status::ok();
}

std::shared_ptr<Connection::Pending>
Connection::addPending(uint64_t requestId, wire::MessageType kind, JobHandlers handlers) {
    auto pending = std::make_shared<Pending>();
    pending->requestId = requestId;
    pending->kind = kind;
    pending->handlers = std::move(handlers);
    std::lock_guard lock(mMutex);
    if (!mFailure.isOk()) {
        pending->done = true;
        pending->failure = mFailure;
    }
    mPending[requestId] = pending;
    return pending;
}

Result<std::shared_ptr<Connection::Pending>> Connection::waitAnswer(uint64_t requestId,
                                                                    int timeoutMs) {
    std::unique_lock lock(mMutex);
    auto found = mPending.find(requestId);
    if (found == mPending.end())
        return Status(ErrorCode::kNotFound, "no request " + std::to_string(requestId) + " pending");
    std::shared_ptr<Pending> pending = found->second;
    auto isDone = [&] { return pending->done; };
    if (timeoutMs < 0) {
        mAnswered.wait(lock, isDone);
    } else if (!mAnswered.wait_for(lock, std::chrono::milliseconds(timeoutMs), isDone)) {
        mPending.erase(requestId);
        return Status(ErrorCode::kDeadlineExceeded,
                      mPeerName + ": no answer within " + std::to_string(timeoutMs) + " ms");
    }
    mPending.erase(requestId);
    if (!pending->failure.isOk()) return pending->failure;
    return pending;
}

Result<wire::Sha256Digest> Connection::upload(wire::ResourceKind kind, std::vector<uint8_t> bytes) {
    const wire::Sha256Digest expected = wire::sha256(bytes);
    const uint64_t id = nextRequestId();
    auto frame = wire::encodeMessageFrame(wire::UploadResource{kind, std::move(bytes)}, id,
                                          {mWelcome.maxFrameBytes}, mWelcome.version);
    if (!frame) return frame.status();
    addPending(id, wire::MessageType::kUploadResource, {});
    if (Status sent = sendFrame(*frame); !sent) {
        std::lock_guard lock(mMutex);
        mPending.erase(id);
        return sent;
    }
    auto pending = waitAnswer(id, answerTimeout());
    if (!pending) return pending.status();
    const wire::Frame& answer = *(*pending)->answer;
    if (answer.header.messageType() == wire::MessageType::kError) {
        auto error = wire::decodeError(answer.payload);
        if (!error) return protocolError(mPeerName, "bad Error: " + error.status().message());
        return wire::statusFromError(*error);
    }
    auto ack = wire::decodeUploadAck(answer.payload);
    if (!ack) return protocolError(mPeerName, "bad UploadAck: " + ack.status().message());
    if (ack->hash != expected)
        return protocolError(mPeerName, "upload stored under " + wire::toHex(ack->hash) +
                                            ", expected " + wire::toHex(expected));
    return ack->hash;
}

Result<uint64_t> Connection::start(EncodedJob encoded, JobHandlers handlers) {
    if (encoded.payload == nullptr)
        return Status(ErrorCode::kInvalidArgument, "an EncodedJob without a payload");
    // Version 1 lists are understood by every server; version 2's form only from 2.
    if (encoded.version >= 2 && mWelcome.version < 2)
        return Status(ErrorCode::kInvalidArgument,
                      "job encoded for protocol " + std::to_string(encoded.version) + ", but " +
                          mPeerName + " speaks " + std::to_string(mWelcome.version) +
                          ": encode it with welcome().version");
    if (isDraining())
        return Status(ErrorCode::kUnavailable,
                      mPeerName + " is draining: submit elsewhere or later");
    const std::vector<uint8_t>& job = *encoded.payload;
    if (job.size() > mWelcome.maxFrameBytes)
        return Status(ErrorCode::kLimitExceeded,
                      "job of " + std::to_string(job.size()) + " bytes is over the server's " +
                          "maxFrameBytes " + std::to_string(mWelcome.maxFrameBytes));
    const uint64_t id = nextRequestId();
    wire::FrameHeader header;
    header.version = mWelcome.version;
    header.type = uint16_t(wire::MessageType::kSubmitJob);
    header.payloadBytes = uint32_t(job.size());
    header.requestId = id;
    const auto prefix = wire::encodeFrameHeader(header);
    addPending(id, wire::MessageType::kSubmitJob, std::move(handlers));
    if (Status sent = sendFrame(prefix, job); !sent) {
        std::lock_guard lock(mMutex);
        mPending.erase(id);
        return sent;
    }
    return id;
}

Result<uint64_t> Connection::start(const wire::JobParams& params, const dl::DisplayList& list,
                                   JobHandlers handlers) {
    auto job = encodeJob(params, list, {}, mWelcome.version);
    if (!job) return job.status();
    return start(std::move(job).value(), std::move(handlers));
}

Result<JobResult> Connection::wait(uint64_t requestId) {
    auto pending = waitAnswer(requestId, -1);
    if (!pending) return pending.status();
    return std::move((*pending)->result);
}

Result<JobResult> Connection::submit(const wire::JobParams& params, const dl::DisplayList& list,
                                     JobHandlers handlers) {
    auto id = start(params, list, std::move(handlers));
    if (!id) return id.status();
    return wait(*id);
}

Status Connection::cancel(uint64_t requestId) {
    auto frame =
        wire::encodeMessageFrame(wire::Cancel{requestId}, nextRequestId(), {}, mWelcome.version);
    if (!frame) return frame.status();
    return sendFrame(*frame);
}

Result<double> Connection::ping() {
    const uint64_t id = nextRequestId();
    const uint64_t nonce = id * 0x9E3779B97F4A7C15ull;
    auto frame = wire::encodeMessageFrame(wire::Ping{nonce}, id, {}, mWelcome.version);
    if (!frame) return frame.status();
    auto pending = addPending(id, wire::MessageType::kPing, {});
    if (Status sent = sendFrame(*frame); !sent) {
        std::lock_guard lock(mMutex);
        mPending.erase(id);
        return sent;
    }
    auto answered = waitAnswer(id, answerTimeout());
    if (!answered) return answered.status();
    auto pong = wire::decodePong((*answered)->answer->payload);
    if (!pong) return protocolError(mPeerName, "bad Pong: " + pong.status().message());
    if (pong->nonce != nonce) return protocolError(mPeerName, "Pong with a different nonce");
    return millisecondsSince(pending->start);
}

} // namespace tessera::client
