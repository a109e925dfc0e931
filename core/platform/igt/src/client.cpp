// OpenIGTLink TCP client (blocking socket, poll() for timeouts).
#include "trident/igt/client.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace trident::igt {

Client::~Client() { close(); }

void Client::connect(const std::string& host, std::uint16_t port, std::chrono::milliseconds timeout,
                     int receive_buffer_bytes) {
    close();
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
        throw std::runtime_error("'" + host + "' is not an IPv4 address");
    }
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    if (receive_buffer_bytes > 0) {
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    int r = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    if (r != 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        r = ::poll(&p, 1, static_cast<int>(timeout.count()));
        int err = 0;
        socklen_t len = sizeof err;
        if (r == 1) ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        if (r != 1 || err != 0) {
            ::close(fd);
            throw std::runtime_error("cannot connect to " + host + ":" + std::to_string(port) + ": " +
                                     (r == 1 ? std::strerror(err) : "timed out"));
        }
    } else if (r != 0) {
        const std::string e = std::strerror(errno);
        ::close(fd);
        throw std::runtime_error("cannot connect to " + host + ":" + std::to_string(port) + ": " + e);
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    fd_ = fd;
    decoder_ = StreamDecoder{};
}

void Client::close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

std::optional<Message> Client::receive(std::chrono::milliseconds timeout) {
    if (auto m = decoder_.next()) return m;
    if (fd_ < 0) throw std::runtime_error("OpenIGTLink client is not connected");
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buf[65536];
    for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        pollfd p{fd_, POLLIN, 0};
        const int r = ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(0, left.count())));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return std::nullopt;
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n == 0) throw std::runtime_error("the OpenIGTLink server closed the connection");
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) continue;
            throw std::runtime_error(std::string("recv: ") + std::strerror(errno));
        }
        bytes_ += static_cast<std::uint64_t>(n);
        decoder_.feed(buf, static_cast<std::size_t>(n));
        if (auto m = decoder_.next()) return m;
    }
}

void Client::send(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw std::runtime_error(std::string("send: ") + std::strerror(errno));
        }
        done += static_cast<std::size_t>(n);
    }
}

}  // namespace trident::igt
