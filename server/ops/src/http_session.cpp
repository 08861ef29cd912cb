// One ops connection: read a header (answering 413 from Content-Length and 100-continue before
// the body is sent), read the body under OpsLimits::maxBodyBytes, route, write, repeat while
// keep-alive. A render leaves the strand twice: decoding runs on the codec pool (MuPDF import
// and JSON parsing are CPU work that must not stall the daemon's I/O threads), rendering on the
// scheduler's workers; the response is posted back to the strand.

#include "http_session.h"

#include "render_call.h"
#include "render_request.h"

#include <algorithm>
#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <chrono>

namespace tessera::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

namespace {

/// How long a refused connection's unread request is drained before the socket closes, so
/// that the client reads the error instead of a reset.
constexpr std::chrono::seconds kDrainTime{1};

HttpResponse textResponse(http::status status, unsigned version, std::string text) {
    return makeResponse(status, version, "text/plain; charset=utf-8", std::move(text));
}

HttpResponse methodNotAllowed(unsigned version, const char* allowed) {
    HttpResponse response = errorResponse(
        {ErrorCode::kInvalidArgument, std::string("method not allowed; use ") + allowed}, version);
    response.result(http::status::method_not_allowed);
    response.set(http::field::allow, allowed);
    return response;
}

std::string_view view(beast::string_view text) { return {text.data(), text.size()}; }

HttpResponse payloadTooLarge(uint64_t limit) {
    HttpResponse response = errorResponse(
        {ErrorCode::kLimitExceeded, "request body over " + std::to_string(limit) + " bytes"}, 11);
    response.result(http::status::payload_too_large);
    return response;
}

/// The readiness the hooks report, or the scheduler's own when the daemon gave none.
bool isReady(const OpsContext& context) {
    if (context.hooks.ready) return context.hooks.ready();
    return context.scheduler.metrics().accepting;
}

HttpResponse metricsResponse(const OpsContext& context, unsigned version) {
    DaemonCounters counters = context.hooks.counters ? context.hooks.counters() : DaemonCounters{};
    const wire::DisplayListCache::Stats bodies = context.bodies.stats();
    counters.bodyCacheHits = bodies.hits, counters.bodyCacheMisses = bodies.misses;
    counters.bodyCacheEvictions = bodies.evictions, counters.bodyCacheBytes = bodies.bytes;
    counters.bodyCacheEntries = bodies.entries;
    return makeResponse(http::status::ok, version, "text/plain; version=0.0.4; charset=utf-8",
                        formatMetrics(context.scheduler.metrics(), counters));
}

/// Milliseconds left of the request timeout for the job's deadline; 0 (none) when unlimited.
uint32_t deadlineFor(const OpsLimits& limits) {
    return std::min(limits.requestTimeoutMs, wire::JobLimits{}.maxDeadlineMs);
}

} // namespace

bool OpsContext::post(std::function<void()> task) {
    std::lock_guard lock(mutex);
    if (pool == nullptr) return false;
    net::post(*pool, std::move(task));
    return true;
}

HttpSession::HttpSession(net::ip::tcp::socket socket, std::shared_ptr<OpsContext> context,
                         bool overLimit)
    : mStream(std::move(socket)), mContext(std::move(context)), mId(mContext->newSessionId()),
      mOverLimit(overLimit) {
    mContext->connections.fetch_add(1);
}

HttpSession::~HttpSession() {
    mContext->connections.fetch_sub(1);
    std::lock_guard lock(mContext->mutex);
    mContext->sessions.erase(mId);
}

void HttpSession::start() {
    {
        std::lock_guard lock(mContext->mutex);
        mContext->sessions[mId] = weak_from_this();
    }
    net::post(mStream.get_executor(), [self = shared_from_this()] {
        if (!self->mOverLimit) return self->readHeader();
        self->sendAndClose(errorResponse(
            {ErrorCode::kUnavailable, "too many connections to the ops port"}, 11, 1000));
    });
}

void HttpSession::close() {
    net::post(mStream.get_executor(), [self = shared_from_this()] {
        beast::error_code ignored;
        self->mStream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
        self->mStream.close();
    });
}

void HttpSession::readHeader() {
    if (mContext->stopped.load()) return mStream.close();
    mParser.emplace();
    mParser->body_limit(mContext->limits.maxBodyBytes);
    mStream.expires_after(std::chrono::milliseconds(mContext->limits.requestTimeoutMs));
    http::async_read_header(
        mStream, mBuffer, *mParser,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->onHeader(ec); });
}

void HttpSession::onHeader(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::eof ||
        ec == net::error::connection_reset)
        return mStream.close();
    if (ec == http::error::body_limit)
        return sendAndClose(payloadTooLarge(mContext->limits.maxBodyBytes));
    if (ec)
        return sendAndClose(
            errorResponse({ErrorCode::kParse, "bad HTTP request: " + ec.message()}, 11));
    mReceivedAt = Clock::now();
    const auto& header = mParser->get();
    if (beast::iequals(header[http::field::expect], "100-continue")) {
        mContinue = std::make_shared<std::string>("HTTP/1.1 100 Continue\r\n\r\n");
        return net::async_write(mStream, net::buffer(*mContinue),
                                [self = shared_from_this()](beast::error_code wec, size_t) {
                                    if (wec) return self->mStream.close();
                                    self->readBody();
                                });
    }
    readBody();
}

void HttpSession::readBody() {
    http::async_read(
        mStream, mBuffer, *mParser,
        [self = shared_from_this()](beast::error_code ec, size_t) { self->onBody(ec); });
}

void HttpSession::onBody(beast::error_code ec) {
    if (ec == http::error::body_limit)
        return sendAndClose(payloadTooLarge(mContext->limits.maxBodyBytes));
    if (ec) return mStream.close();
    mStream.expires_never(); // the job's deadline bounds the render; the write sets its own
    try {
        route(mParser->release());
    } catch (const std::exception& e) {
        send(errorResponse({ErrorCode::kInternal, e.what()}, 11), false);
    }
}

void HttpSession::route(HttpRequest&& request) {
    const RequestTarget target = splitTarget(view(request.target()));
    const unsigned version = request.version();
    const bool keepAlive = request.keep_alive();
    const bool get = request.method() == http::verb::get;
    if (target.path == "/healthz") {
        if (!get) return send(methodNotAllowed(version, "GET"), keepAlive);
        const bool healthy = !mContext->hooks.healthy || mContext->hooks.healthy();
        return send(healthy
                        ? textResponse(http::status::ok, version, "ok\n")
                        : textResponse(http::status::service_unavailable, version, "unhealthy\n"),
                    keepAlive);
    }
    if (target.path == "/readyz") {
        if (!get) return send(methodNotAllowed(version, "GET"), keepAlive);
        return send(isReady(*mContext)
                        ? textResponse(http::status::ok, version, "ready\n")
                        : textResponse(http::status::service_unavailable, version, "not ready\n"),
                    keepAlive);
    }
    if (target.path == "/metrics") {
        if (!get) return send(methodNotAllowed(version, "GET"), keepAlive);
        return send(metricsResponse(*mContext, version), keepAlive);
    }
    if (target.path == "/v1/render") {
        if (request.method() != http::verb::post)
            return send(methodNotAllowed(version, "POST"), keepAlive);
        return startRenderRequest(std::move(request));
    }
    HttpResponse notFound = errorResponse(
        {ErrorCode::kNotFound, "no such path '" + std::string(target.path) + "'"}, version);
    notFound.result(http::status::not_found);
    send(std::move(notFound), keepAlive);
}

void HttpSession::startRenderRequest(HttpRequest&& request) {
    auto shared = std::make_shared<HttpRequest>(std::move(request));
    const bool posted = mContext->post([self = shared_from_this(), shared] {
        try {
            self->decodeAndSubmit(*shared);
        } catch (const std::exception& e) {
            const unsigned version = shared->version();
            net::post(self->mStream.get_executor(), [self, version, what = std::string(e.what())] {
                self->send(errorResponse({ErrorCode::kInternal, what}, version), false);
            });
        }
    });
    if (!posted)
        send(errorResponse({ErrorCode::kUnavailable, "the ops server is stopping"},
                           shared->version()),
             false);
}

/// On the codec pool: parse, decode, plan and submit; the answer is posted to the strand.
void HttpSession::decodeAndSubmit(const HttpRequest& request) {
    const unsigned version = request.version();
    const bool keepAlive = request.keep_alive();
    auto reply = [self = shared_from_this(), version, keepAlive](RenderOutcome&& outcome) {
        net::post(
            self->mStream.get_executor(), [self, version, keepAlive, outcome = std::move(outcome)] {
                if (!outcome.status.isOk())
                    return self->send(errorResponse(outcome.status, version, outcome.retryAfterMs),
                                      keepAlive);
                self->send(pngResponse(outcome.png, version), keepAlive);
            });
    };
    auto query = parseRenderQuery(splitTarget(view(request.target())).query);
    if (!query) return reply({query.status(), 0, {}});
    bool kept = false;
    auto list = decodeRenderBody(view(request[http::field::content_type]), request.body(),
                                 query->page, &mContext->bodies, &kept);
    if (!list) return reply({list.status(), 0, {}});
    auto params = renderJobParams(*query, *list, deadlineFor(mContext->limits));
    if (!params) return reply({params.status(), 0, {}});
    if (mContext->stopped.load())
        return reply({{ErrorCode::kUnavailable, "the ops server is stopping"}, 0, {}});
    std::weak_ptr<OpsContext> context = mContext;
    auto postWork = [context](std::function<void()> task) {
        auto alive = context.lock();
        return alive && alive->post(std::move(task));
    };
    // A body the cache keeps comes back as the same list: its geometry is worth keeping too.
    (void)startRender(mContext->scheduler, mId, *params, std::move(list).value(), mReceivedAt,
                      std::move(reply), std::move(postWork),
                      kept ? ListReuse::kShared : ListReuse::kThisJobOnly);
}

void HttpSession::send(HttpResponse&& response, bool keepAlive) {
    keepAlive = keepAlive && !mContext->stopped.load();
    response.keep_alive(keepAlive);
    mResponse = std::make_shared<HttpResponse>(std::move(response));
    mStream.expires_after(std::chrono::milliseconds(mContext->limits.requestTimeoutMs));
    http::async_write(mStream, *mResponse,
                      [self = shared_from_this(), keepAlive](beast::error_code ec, size_t) {
                          self->onWrite(keepAlive, ec);
                      });
}

void HttpSession::onWrite(bool keepAlive, beast::error_code ec) {
    mResponse.reset();
    if (ec) return mStream.close();
    if (!keepAlive) {
        beast::error_code ignored;
        mStream.socket().shutdown(net::ip::tcp::socket::shutdown_send, ignored);
        return drainAndClose();
    }
    readHeader();
}

void HttpSession::sendAndClose(HttpResponse&& response) { send(std::move(response), false); }

/// Reads and drops what the client still sends, for kDrainTime at most, then closes.
void HttpSession::drainAndClose() {
    mStream.expires_after(kDrainTime);
    mBuffer.consume(mBuffer.size());
    mStream.async_read_some(mBuffer.prepare(4096),
                            [self = shared_from_this()](beast::error_code ec, size_t) {
                                if (ec) return self->mStream.close();
                                self->drainAndClose();
                            });
}

} // namespace tessera::server
