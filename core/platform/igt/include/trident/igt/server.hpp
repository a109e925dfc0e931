#pragma once
// OpenIGTLink server for the live tracking stream (3D Slicer's OpenIGTLinkIF, PLUS clients, ...).
//
// publish() is called on the tracking thread for every frame. It encodes the frame once (a
// TRANSFORM per tool named "<Tool>To<Reference>", a TDATA with all tools, and a STATUS for every
// tool or camera whose status changed) and appends it to each client's bounded queue; it never
// waits for the network. One I/O thread accepts clients and writes the queues with non-blocking
// sockets. A client whose queue is full loses its oldest unsent frame (counted per client), so a
// stalled client never slows the tracking thread or the other clients. Clients that disconnect are
// dropped; a client that connects gets the current status of every tool and camera first.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "trident/igt/igtl_codec.hpp"
#include "trident/sdk/tracker.hpp"

namespace trident::igt {

struct ServerOptions {
    std::string address = "127.0.0.1";  // IPv4 address to bind; "0.0.0.0" for every interface
    std::string interface_name;         // when set, bind to this interface's IPv4 address instead
    std::uint16_t port = 18944;         // 0: an ephemeral port (see Server::port())
    int header_version = 2;             // 2: protocol v3 with metadata; 1: protocol v2, no metadata
    std::string reference_tool;         // empty: poses relative to the tracker
    std::string tracker_name = "Tracker";
    bool send_transforms = true;
    bool send_tdata = true;
    bool send_status = true;
    // Send TRANSFORMs (and TDATA elements) of poses that are not usable (flagged TransformValid =
    // false). Off: such tools are left out until their pose is usable again.
    bool send_invalid = false;
    std::size_t queue_frames = 128;  // per client; a full queue drops its oldest frame
    int send_buffer_bytes = 0;       // SO_SNDBUF per client socket (0: the system's)
    std::size_t max_clients = 16;
};

struct ClientStats {
    std::uint64_t id = 0;
    std::string peer;  // "127.0.0.1:50124"
    std::uint64_t frames_sent = 0;     // frames written completely
    std::uint64_t frames_dropped = 0;  // frames dropped because the queue was full
    std::uint64_t status_sent = 0;
    std::uint64_t bytes_sent = 0;
    std::size_t queued = 0;
};

struct ServerStats {
    std::uint16_t port = 0;
    std::string address;
    std::uint64_t frames_published = 0;
    std::uint64_t connections = 0;     // accepted since start
    std::uint64_t disconnections = 0;
    std::uint64_t refused = 0;         // over max_clients
    std::uint64_t frames_sent = 0;     // over all clients, including those gone
    std::uint64_t frames_dropped = 0;  // over all clients, including those gone
    std::vector<ClientStats> clients;  // connected now
};

class Server {
public:
    // Checks the options (device names fit in 20 characters, ...); throws std::invalid_argument.
    Server(ServerOptions options, std::vector<std::string> tools);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Binds and listens, then starts the I/O thread. Throws std::runtime_error (address in use, no
    // such interface, ...).
    void start();
    void stop();
    bool running() const { return running_; }
    std::uint16_t port() const { return bound_port_; }
    const std::string& address() const { return bound_address_; }

    // Encodes and queues one frame for every client. Never blocks on the network.
    void publish(const TrackingFrame& frame);

    ServerStats stats() const;
    // "OpenIGTLink 127.0.0.1:18944: 2 clients, 5400 frames sent, 12 dropped"
    std::string statusLine() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    ServerOptions options_;
    std::atomic<bool> running_{false};
    std::uint16_t bound_port_ = 0;
    std::string bound_address_;
};

// Resolves an interface name ("eth0", "lo") to its IPv4 address; nullopt when it has none.
std::optional<std::string> interfaceAddress(const std::string& interface_name);

}  // namespace trident::igt
