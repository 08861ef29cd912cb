#pragma once
/// \file
/// Listener: one bound Unix or TCP acceptor. Both kinds accept into the same generic stream
/// socket type, so a Session does not care which listener its connection came from.

#include "tessera/dl/status.h"
#include "tessera/server/daemon_config.h"

#include <boost/asio/basic_socket_acceptor.hpp>
#include <boost/asio/generic/stream_protocol.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace tessera::server {

/// Thread-safety: open() on any thread before the I/O threads run; start() and stop() on an
/// I/O thread (they touch the acceptor); bound() anywhere after open().
class Listener {
  public:
    using Socket = boost::asio::generic::stream_protocol::socket;
    /// Called on an I/O thread with each accepted connection (its executor a new strand).
    using AcceptHandler = std::function<void(Socket socket, const std::string& peer)>;

    /// Binds and listens. Unix: a stale socket file is removed first (one a live daemon still
    /// answers on is kIo "in use"), and the new one is made mode 0660. TCP: SO_REUSEADDR; port
    /// 0 takes a free port. Errors: kIo naming the address and the system error.
    static Result<std::unique_ptr<Listener>>
    open(boost::asio::io_context& io, const ListenAddress& address, AcceptHandler onAccept);
    ~Listener();

    /// Starts the accept loop.
    void start();
    /// Closes the acceptor (removing a Unix socket file); pending accepts end.
    void stop();
    /// The address as bound (TCP port 0 replaced by the real port).
    const ListenAddress& bound() const { return mBound; }

  private:
    using Acceptor = boost::asio::basic_socket_acceptor<boost::asio::generic::stream_protocol>;
    Listener(boost::asio::io_context& io, ListenAddress address, AcceptHandler onAccept);
    void acceptNext();

    boost::asio::io_context& mIo;
    Acceptor mAcceptor;
    ListenAddress mBound;
    AcceptHandler mOnAccept;
    std::optional<Socket> mPending;
    boost::asio::steady_timer mBackoff; ///< after a failed accept (EMFILE...), before the next
    bool mStopped = false;
};

} // namespace tessera::server
