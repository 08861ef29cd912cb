// startOpsServer: parses the address, binds the listener on the caller's io_context and owns
// the codec pool. Sessions hold the shared OpsContext, not this object, so a completion that
// arrives after stop() finds live state and answers nothing.

#include "tessera/server/ops_server.h"

#include "http_session.h"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <charconv>
#include <vector>

namespace tessera::server {

namespace net = boost::asio;
using net::ip::tcp;

namespace {

/// Threads that decode request bodies and encode PNGs, off the I/O threads and the workers.
constexpr uint32_t kCodecThreads = 2;

Result<tcp::endpoint> parseEndpoint(const std::string& hostPort) {
    const size_t colon = hostPort.rfind(':');
    if (colon == std::string::npos || colon + 1 == hostPort.size())
        return Status(ErrorCode::kInvalidArgument, "ops address '" + hostPort + "' has no :port");
    std::string host = hostPort.substr(0, colon);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
        host = host.substr(1, host.size() - 2);
    if (host == "localhost") host = "127.0.0.1";
    uint16_t port = 0;
    const char* first = hostPort.data() + colon + 1;
    const char* last = hostPort.data() + hostPort.size();
    const auto [ptr, ec] = std::from_chars(first, last, port);
    if (ec != std::errc() || ptr != last)
        return Status(ErrorCode::kInvalidArgument, "ops address '" + hostPort + "': bad port");
    boost::system::error_code addressError;
    const net::ip::address address = net::ip::make_address(host, addressError);
    if (addressError)
        return Status(ErrorCode::kInvalidArgument,
                      "ops address '" + hostPort + "': '" + host + "' is not an IP address");
    return tcp::endpoint(address, port);
}

/// Accepts connections until closed; each becomes an HttpSession on its own strand.
class Listener : public std::enable_shared_from_this<Listener> {
  public:
    Listener(net::io_context& io, std::shared_ptr<OpsContext> context)
        : mIo(io), mAcceptor(net::make_strand(io)), mContext(std::move(context)) {}

    Status bind(const tcp::endpoint& endpoint) {
        boost::system::error_code ec;
        mAcceptor.open(endpoint.protocol(), ec);
        if (!ec) mAcceptor.set_option(net::socket_base::reuse_address(true), ec);
        if (!ec) mAcceptor.bind(endpoint, ec);
        if (!ec) mAcceptor.listen(net::socket_base::max_listen_connections, ec);
        if (ec)
            return {ErrorCode::kIo, "cannot listen on " + endpoint.address().to_string() + ":" +
                                        std::to_string(endpoint.port()) + ": " + ec.message()};
        mPort = mAcceptor.local_endpoint(ec).port();
        return Status::ok();
    }
    uint16_t port() const { return mPort; }

    void accept() {
        mAcceptor.async_accept(
            net::make_strand(mIo),
            [self = shared_from_this()](boost::system::error_code ec, tcp::socket socket) {
                self->onAccept(ec, std::move(socket));
            });
    }
    /// From any thread.
    void close() {
        net::post(mAcceptor.get_executor(), [self = shared_from_this()] {
            boost::system::error_code ignored;
            self->mAcceptor.close(ignored);
        });
    }

  private:
    void onAccept(boost::system::error_code ec, tcp::socket socket) {
        if (ec == net::error::operation_aborted || !mAcceptor.is_open() || mContext->stopped.load())
            return;
        if (!ec) {
            const bool overLimit = mContext->connections.load() >= mContext->limits.maxConnections;
            std::make_shared<HttpSession>(std::move(socket), mContext, overLimit)->start();
        }
        accept(); // an accept error (out of descriptors, ...) drops one connection, not the port
    }

    net::io_context& mIo;
    tcp::acceptor mAcceptor;
    std::shared_ptr<OpsContext> mContext;
    uint16_t mPort = 0;
};

class OpsServerImpl final : public OpsServer {
  public:
    OpsServerImpl(std::shared_ptr<OpsContext> context, std::shared_ptr<Listener> listener)
        : mContext(std::move(context)), mListener(std::move(listener)), mPool(kCodecThreads) {
        std::lock_guard lock(mContext->mutex);
        mContext->pool = &mPool;
    }
    ~OpsServerImpl() override { stop(); }

    uint16_t port() const override { return mListener->port(); }

    void stop() override {
        if (mContext->stopped.exchange(true)) return;
        std::vector<std::shared_ptr<HttpSession>> open;
        {
            std::lock_guard lock(mContext->mutex);
            mContext->pool = nullptr;
            for (auto& [id, weak] : mContext->sessions)
                if (auto session = weak.lock()) open.push_back(std::move(session));
        }
        mListener->close();
        for (auto& session : open) {
            mContext->scheduler.cancelSession(session->id());
            session->close();
        }
        open.clear();
        // Queued decodes are dropped; one running finishes (it cannot be interrupted).
        mPool.stop();
        mPool.join();
    }

  private:
    std::shared_ptr<OpsContext> mContext;
    std::shared_ptr<Listener> mListener;
    net::thread_pool mPool;
};

} // namespace

Result<std::unique_ptr<OpsServer>> startOpsServer(net::io_context& io, const std::string& hostPort,
                                                  Scheduler& scheduler, OpsHooks hooks,
                                                  OpsLimits limits) {
    auto endpoint = parseEndpoint(hostPort);
    if (!endpoint) return endpoint.status();
    try {
        auto context = std::make_shared<OpsContext>(scheduler, std::move(hooks), limits);
        auto listener = std::make_shared<Listener>(io, context);
        TESSERA_RETURN_IF_ERROR(listener->bind(*endpoint));
        auto server = std::make_unique<OpsServerImpl>(context, listener);
        listener->accept();
        return std::unique_ptr<OpsServer>(std::move(server));
    } catch (const std::exception& e) {
        return Status(ErrorCode::kIo, std::string("cannot start the ops server: ") + e.what());
    }
}

} // namespace tessera::server
