// SPDX-License-Identifier: Apache-2.0
// DropProxy: a loopback TCP relay that really drops a connection — the first one is
// closed (both ways) after `cut_after` bytes from the server have been relayed to the
// client; later connections are relayed in full. Lets tests break a table stream in the
// middle without touching the client or the server.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace caustics::testing {

class DropProxy {
  public:
    // `cut_after` value: cut the first connection just before the first HTTP/2 frame that
    // ends a call from the server (HEADERS with END_STREAM: the trailers carrying the
    // status), so the client gets every message of that call but never its status.
    static constexpr std::uint64_t k_before_trailers = ~std::uint64_t{0};

    // Listens on 127.0.0.1 (ephemeral port) and relays to 127.0.0.1:upstream_port.
    // CHECK-fails when no socket can be bound.
    DropProxy(int upstream_port, std::uint64_t cut_after);
    // Stops accepting, closes every connection and joins the threads.
    ~DropProxy();
    DropProxy(const DropProxy&) = delete;
    DropProxy& operator=(const DropProxy&) = delete;

    // Returns the port to connect to.
    int port() const { return m_port; }
    // Returns the number of connections accepted so far.
    int connections() const { return m_connections.load(); }
    // True once the first connection was cut.
    bool cut() const { return m_cut.load(); }

  private:
    void accept_loop();
    void relay(int client, int server, bool cut_this_one);

    int m_upstream_port;
    std::uint64_t m_cut_after;
    int m_listen_fd = -1;
    int m_port = 0;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_cut{false};
    std::atomic<int> m_connections{0};
    std::thread m_acceptor;
    std::vector<std::thread> m_relays;  // touched by the acceptor thread only
};

}  // namespace caustics::testing
