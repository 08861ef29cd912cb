#pragma once
/// \file
/// A client session with a Tessera daemon (protocol/wire/PROTOCOL.md): hello, uploads, jobs,
/// cancel, ping, drain. One reader thread per connection receives every frame and routes it to
/// the request it answers, so many jobs can be in flight on one connection (pipelining).

#include "tessera/client/socket_stream.h"
#include "tessera/dl/display_list.h"
#include "tessera/wire/job_params.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/submit_job.h"
#include "tessera/wire/tile.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tessera::client {

/// How to open a connection.
struct ConnectOptions {
    std::string token;                  ///< shared secret for the Hello; empty = none
    std::string clientName = "tessera"; ///< shown in the server's logs and metrics
    /// Limit for connecting, for the hello exchange, and for ping() and upload() answers,
    /// milliseconds; 0 = no limit. Jobs themselves are never timed out by the client.
    uint32_t timeoutMs = 10'000;
};

/// Callbacks of one job. They run on the connection's reader thread, one at a time, in frame
/// order; they must not block for long (other jobs' frames wait) and must not call wait() or
/// submit() on the same connection. Any may be empty.
struct JobHandlers {
    /// The server accepted the job; it has `totalTiles` tiles.
    std::function<void(uint32_t totalTiles)> onAccepted;
    /// One tile. `tile.pixels` points into the frame and is valid only during the call.
    std::function<void(const wire::TileView& tile)> onTile;
    /// `done` of `total` tiles rendered. Returning false cancels the job (as cancel()).
    std::function<bool(uint32_t done, uint32_t total)> onProgress;
};

/// How a job ended, as far as the server is concerned.
struct JobResult {
    /// kOk: every tile arrived. Otherwise the refusal (kBusy, a validation code, kAlreadyExists,
    /// kUnavailable while draining) or the JobDone status (kCancelled, kDeadlineExceeded, ...).
    Status status;
    bool accepted = false;                 ///< the server sent Progress (false: refused at once)
    bool retryable = false;                ///< kBusy, kUnavailable, or an Error marked retryable
    uint32_t retryAfterMs = 0;             ///< kBusy (and retryable Errors): the server's hint
    uint32_t commandIndex = dl::kNone;     ///< validation errors: the offending command
    uint32_t totalTiles = 0;               ///< from the first Progress
    uint32_t tiles = 0;                    ///< Tile frames received
    std::vector<std::string> backendsUsed; ///< distinct tile backends, in first-seen order
    double firstTileMs = 0;                ///< submit → first tile, milliseconds (0: no tile)
    double totalMs = 0;                    ///< submit → final answer, milliseconds
};

/// An encoded SubmitJob payload, reusable for many submissions (the request id lives in the
/// frame header, not the payload). Immutable; share it between threads freely.
struct EncodedJob {
    std::shared_ptr<const std::vector<uint8_t>> payload;
    /// The protocol version it was encoded for: from 2 the list travels in the form the
    /// server keeps decoded (a job sent again with the same list skips decoding and shares
    /// its prepared geometry); a server that speaks only 1 refuses such a job.
    uint16_t version = wire::kMaxProtocolVersion;
};

/// Encodes `params` + `list` once, for protocol `version` (Connection::welcome().version, or
/// the newest for a server known to speak it). Errors: those of wire::encode(SubmitJob).
[[nodiscard]] Result<EncodedJob> encodeJob(const wire::JobParams& params,
                                           const dl::DisplayList& list,
                                           std::vector<wire::ResourceRef> resources = {},
                                           uint16_t version = wire::kMaxProtocolVersion);

/// A connected, greeted session. Thread-safe: every method may be called from any thread;
/// several threads may have jobs in flight at once. Destruction closes the socket (the server
/// cancels this connection's jobs) and joins the reader thread; jobs still waited on end kIo.
class Connection {
  public:
    /// Connects and exchanges Hello/Welcome. Errors: kInvalidArgument (bad address), kIo
    /// (cannot connect, connection closed or timed out during the hello), kUnauthenticated
    /// (token refused), kProtocol (no common version, or the server broke the protocol).
    [[nodiscard]] static Result<std::unique_ptr<Connection>>
    connect(const std::string& address, const ConnectOptions& options = {});
    /// Greets over an already connected stream (tests use socketpair()).
    [[nodiscard]] static Result<std::unique_ptr<Connection>>
    handshake(SocketStream stream, const ConnectOptions& options, std::string peerName);

    ~Connection();
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    /// What the server said in its Welcome (version, name, limits).
    const wire::Welcome& welcome() const { return mWelcome; }

    /// Stores `bytes` on the server; returns the SHA-256 it is stored under (checked against
    /// our own hash). Errors: the server's Error, kProtocol on a wrong hash, kIo,
    /// kDeadlineExceeded.
    [[nodiscard]] Result<wire::Sha256Digest> upload(wire::ResourceKind kind,
                                                    std::vector<uint8_t> bytes);

    /// Sends a job and returns its request id at once; answers go to `handlers` until wait()
    /// collects the result. Errors: kIo (connection gone), kUnavailable (server draining),
    /// kInvalidArgument (a job encoded for a newer protocol than the server speaks), and
    /// encodeJob()'s.
    [[nodiscard]] Result<uint64_t> start(EncodedJob job, JobHandlers handlers = {});
    [[nodiscard]] Result<uint64_t> start(const wire::JobParams& params, const dl::DisplayList& list,
                                         JobHandlers handlers = {});
    /// Blocks until job `requestId` has its final answer and returns it (once). A refusal or a
    /// failed job is a JobResult with a non-ok status; the Result itself fails only when the
    /// connection failed before the end (kIo, kProtocol; kUnavailable if it closed after a
    /// Drain) or the id is unknown (kNotFound).
    [[nodiscard]] Result<JobResult> wait(uint64_t requestId);
    /// start() then wait().
    [[nodiscard]] Result<JobResult> submit(const wire::JobParams& params,
                                           const dl::DisplayList& list, JobHandlers handlers = {});

    /// Asks the server to stop job `requestId` (it ends with JobDone Cancelled). Ignored for
    /// unknown or finished jobs. Safe from any thread, including handlers.
    Status cancel(uint64_t requestId);

    /// Round trip of a Ping, milliseconds. Errors: kIo, kDeadlineExceeded.
    [[nodiscard]] Result<double> ping();

    /// True once the server sent Drain: new jobs should go elsewhere.
    bool isDraining() const { return mDraining.load(); }
    /// Ok while the connection works; afterwards, why it failed.
    Status health() const;

  private:
    struct Pending;
    Connection(SocketStream stream, wire::FrameReader frames, wire::Welcome welcome,
               std::string peerName, uint32_t timeoutMs);

    uint64_t nextRequestId() { return mNextRequestId.fetch_add(1); }
    Status sendFrame(std::span<const uint8_t> frame, std::span<const uint8_t> tail = {});
    std::shared_ptr<Pending> addPending(uint64_t requestId, wire::MessageType kind,
                                        JobHandlers handlers);
    Result<std::shared_ptr<Pending>> waitAnswer(uint64_t requestId, int timeoutMs);
    void readLoop();
    Status dispatch(const wire::Frame& frame);
    Status dispatchJobFrame(const wire::Frame& frame, Pending& pending);
    Status onTile(const wire::Frame& frame, Pending& pending);
    void finish(Pending& pending);
    void failAll(const Status& status);
    void answerPing(const wire::Frame& frame);
    int answerTimeout() const { return mTimeoutMs == 0 ? -1 : int(mTimeoutMs); }

    SocketStream mStream;
    wire::FrameReader mFrames; ///< used by the reader thread only (the hello's before it)
    wire::Welcome mWelcome;
    uint32_t mTimeoutMs = 0;
    std::string mPeerName;
    std::atomic<uint64_t> mNextRequestId{2}; ///< 1 is the Hello
    std::atomic<bool> mDraining{false};
    std::mutex mSendMutex;
    mutable std::mutex mMutex; ///< guards mPending, mFailure and each Pending's answer fields
    std::condition_variable mAnswered;
    std::map<uint64_t, std::shared_ptr<Pending>> mPending;
    Status mFailure; ///< set once the reader stopped
    std::thread mReader;
};

} // namespace tessera::client
