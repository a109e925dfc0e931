#pragma once
// A minimal OpenIGTLink TCP client: connects, and receives and decodes messages (header versions 1
// and 2, with metadata). Used by the tests and by tools that check a running server.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "trident/igt/igtl_codec.hpp"

namespace trident::igt {

class Client {
public:
    Client() = default;
    ~Client();
    Client(const Client&) = delete;
    Client& operator=(const Client&) = delete;

    // Connects to host:port (IPv4), waiting at most `timeout`; throws std::runtime_error on failure.
    // `receive_buffer_bytes` > 0 sets SO_RCVBUF before connecting (a small one makes a stalled
    // client's socket fill quickly).
    void connect(const std::string& host, std::uint16_t port, std::chrono::milliseconds timeout,
                 int receive_buffer_bytes = 0);
    void close();
    bool connected() const { return fd_ >= 0; }

    // The next message, waiting at most `timeout`; nullopt on timeout. Throws ProtocolError on a
    // malformed message and std::runtime_error when the server closed the connection.
    std::optional<Message> receive(std::chrono::milliseconds timeout);
    // Sends raw bytes (e.g. an encoded message) to the server.
    void send(const std::string& bytes);

    std::uint64_t bytesReceived() const { return bytes_; }

private:
    int fd_ = -1;
    StreamDecoder decoder_;
    std::uint64_t bytes_ = 0;
};

}  // namespace trident::igt
