// SPDX-License-Identifier: Apache-2.0
#include "tests/integration/worker_drop_proxy.h"

#include <algorithm>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/util/check.h"

namespace caustics::testing {
namespace {

sockaddr_in loopback(int port) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return addr;
}

// Writes all of data; false when the peer is gone.
bool write_all(int fd, const char* data, std::size_t size) {
    while (size > 0) {
        const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
        if (n <= 0)
            return false;
        data += n;
        size -= static_cast<std::size_t>(n);
    }
    return true;
}

// Scans server -> client HTTP/2 bytes (after the 9-byte frame headers) for the first
// trailers frame: HEADERS (type 1) with END_STREAM (flag 1) on a call's stream.
class TrailerScanner {
  public:
    // Returns how many bytes of `data` precede the trailers frame's header, or `size`
    // when it does not start in `data`.
    std::size_t before_trailers(const char* data, std::size_t size) {
        std::size_t i = 0;
        while (i < size) {
            if (m_skip > 0) {
                const std::size_t take =
                    static_cast<std::size_t>(std::min<std::uint64_t>(m_skip, size - i));
                i += take;
                m_skip -= take;
                continue;
            }
            const std::size_t start = m_header.empty() ? i : 0;
            while (i < size && m_header.size() < 9)
                m_header.push_back(static_cast<unsigned char>(data[i++]));
            if (m_header.size() < 9)
                break;
            const std::uint64_t length =
                (std::uint64_t{m_header[0]} << 16) | (m_header[1] << 8) | m_header[2];
            const std::uint32_t stream =
                ((m_header[5] & 0x7fu) << 24) | (m_header[6] << 16) | (m_header[7] << 8) |
                m_header[8];
            const bool trailers = m_header[3] == 1 && (m_header[4] & 1) != 0 && stream != 0;
            m_header.clear();
            if (trailers)
                return start;
            m_skip = length;
        }
        return size;
    }

  private:
    std::uint64_t m_skip = 0;              // payload bytes of the current frame left
    std::vector<unsigned char> m_header;   // a frame header read so far
};

}  // namespace

DropProxy::DropProxy(int upstream_port, std::uint64_t cut_after)
    : m_upstream_port(upstream_port), m_cut_after(cut_after) {
    m_listen_fd = ::socket(AF_INET, SOCK_STREAM, 0);
    CAUSTICS_CHECK(m_listen_fd >= 0);
    sockaddr_in addr = loopback(0);
    CAUSTICS_CHECK(::bind(m_listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    CAUSTICS_CHECK(::listen(m_listen_fd, 16) == 0);
    socklen_t len = sizeof addr;
    CAUSTICS_CHECK(::getsockname(m_listen_fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
    m_port = ntohs(addr.sin_port);
    m_acceptor = std::thread([this] { accept_loop(); });
}

DropProxy::~DropProxy() {
    m_stop.store(true);
    m_acceptor.join();  // joins the relays too
    ::close(m_listen_fd);
}

void DropProxy::accept_loop() {
    while (!m_stop.load()) {
        pollfd p{m_listen_fd, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0)
            continue;
        const int client = ::accept(m_listen_fd, nullptr, nullptr);
        if (client < 0)
            continue;
        const int server = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in addr = loopback(m_upstream_port);
        if (server < 0 ||
            ::connect(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
            ::close(client);
            if (server >= 0)
                ::close(server);
            continue;
        }
        const bool first = m_connections.fetch_add(1) == 0;
        m_relays.emplace_back([this, client, server, first] { relay(client, server, first); });
    }
    for (std::thread& t : m_relays)
        t.join();
}

void DropProxy::relay(int client, int server, bool cut_this_one) {
    std::uint64_t downstream = 0;  // server -> client bytes relayed
    TrailerScanner scanner;
    const bool at_trailers = m_cut_after == k_before_trailers;
    char buffer[16384];
    bool open = true;
    while (open && !m_stop.load()) {
        pollfd p[2] = {{client, POLLIN, 0}, {server, POLLIN, 0}};
        if (::poll(p, 2, 50) <= 0)
            continue;
        for (int side = 0; side < 2 && open; ++side) {
            if (!(p[side].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            const int from = side == 0 ? client : server;
            const int to = side == 0 ? server : client;
            ssize_t n = ::recv(from, buffer, sizeof buffer, 0);
            if (n <= 0) {
                open = false;
                break;
            }
            std::size_t size = static_cast<std::size_t>(n);
            if (side == 1 && cut_this_one && at_trailers) {
                const std::size_t keep = scanner.before_trailers(buffer, size);
                if (!write_all(to, buffer, keep) || keep < size) {
                    m_cut.store(keep < size);
                    open = false;
                }
                continue;
            }
            if (side == 1 && cut_this_one) {
                size = static_cast<std::size_t>(
                    std::min<std::uint64_t>(size, m_cut_after - downstream));
                downstream += size;
            }
            if (!write_all(to, buffer, size))
                open = false;
            if (side == 1 && cut_this_one && downstream >= m_cut_after) {
                m_cut.store(true);
                open = false;
            }
        }
    }
    ::shutdown(client, SHUT_RDWR);
    ::shutdown(server, SHUT_RDWR);
    ::close(client);
    ::close(server);
}

}  // namespace caustics::testing
