#pragma once
/// \file
/// One HTTP/1.1 connection of the ops port (keep-alive, one request at a time), and the state
/// every connection of one OpsServer shares.

#include "http_responses.h"
#include "tessera/server/ops_server.h"
#include "tessera/wire/list_cache.h"

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/parser.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

namespace tessera::server {

class HttpSession;

/// State shared by the listener, the sessions and the render tasks of one OpsServer; kept
/// alive by whoever still holds it (a session may outlive the server object by a completion).
/// Thread-safety: the atomics and the mutex-guarded members may be used from any thread.
struct OpsContext {
    OpsContext(Scheduler& s, OpsHooks h, OpsLimits l)
        : scheduler(s), hooks(std::move(h)), limits(l), bodies({l.bodyCacheBytes}) {}

    Scheduler& scheduler;
    const OpsHooks hooks;
    const OpsLimits limits;
    wire::DisplayListCache bodies; ///< decoded render bodies (OpsLimits::bodyCacheBytes)
    std::atomic<uint32_t> connections = 0;
    std::atomic<bool> stopped = false;
    std::atomic<uint64_t> nextSession = 0;

    /// Runs `task` on the codec pool (decode, import, PNG encode); false once stopped.
    bool post(std::function<void()> task);
    /// A new session id. The top bit is set so that ops ids never meet the socket sessions'
    /// ids, which the daemon counts up from 0.
    SessionId newSessionId() { return (1ull << 63) | nextSession.fetch_add(1); }

    std::mutex mutex;
    boost::asio::thread_pool* pool = nullptr; ///< owned by the OpsServer; null once stopped
    std::map<SessionId, std::weak_ptr<HttpSession>> sessions;
};

/// One accepted connection. Lives as long as an operation of it is pending (shared_from_this);
/// all its members are used on its socket's strand only, except close().
class HttpSession : public std::enable_shared_from_this<HttpSession> {
  public:
    /// `overLimit`: the connection is one over OpsLimits::maxConnections and is answered 503.
    HttpSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<OpsContext> context,
                bool overLimit);
    ~HttpSession();
    HttpSession(const HttpSession&) = delete;
    HttpSession& operator=(const HttpSession&) = delete;

    SessionId id() const { return mId; }
    /// Registers the session and starts reading. Call once, after construction.
    void start();
    /// Closes the socket (from any thread: posted to the strand).
    void close();

  private:
    void readHeader();
    void onHeader(boost::beast::error_code ec);
    void readBody();
    void onBody(boost::beast::error_code ec);
    void route(HttpRequest&& request);
    void startRenderRequest(HttpRequest&& request);
    void decodeAndSubmit(const HttpRequest& request);
    void send(HttpResponse&& response, bool keepAlive);
    void onWrite(bool keepAlive, boost::beast::error_code ec);
    void sendAndClose(HttpResponse&& response);
    void drainAndClose();

    boost::beast::tcp_stream mStream;
    boost::beast::flat_buffer mBuffer;
    std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> mParser;
    std::shared_ptr<HttpResponse> mResponse; ///< the one being written
    std::shared_ptr<std::string> mContinue;  ///< "100 Continue", while being written
    std::shared_ptr<OpsContext> mContext;
    const SessionId mId;
    const bool mOverLimit;
    Clock::time_point mReceivedAt; ///< when the current request's header arrived
};

} // namespace tessera::server
