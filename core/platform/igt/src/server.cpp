// OpenIGTLink server: encode on the tracking thread, per-client bounded queues, one I/O thread with
// non-blocking sockets and poll().
#include "trident/igt/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <sstream>
#include <stdexcept>

#include "trident/igt/sequence_file.hpp"
#include "trident/igt/tracking_sequence.hpp"

namespace trident::igt {

namespace {

struct Packet {
    std::shared_ptr<const std::string> bytes;
    bool is_frame = true;  // a frame's batch (droppable); false: a STATUS message
};

struct Connection {
    int fd = -1;
    ClientStats stats;
    std::deque<Packet> queue;
    std::size_t offset = 0;  // bytes of queue.front() already sent
    bool sending = false;    // the I/O thread is writing queue.front()
    bool closed = false;
};

int statusCode(ToolStatus s) {
    switch (s) {
        case ToolStatus::OK:
        case ToolStatus::PARTIALLY_VISIBLE:
        case ToolStatus::DEGRADED: return status_code::kOk;
        case ToolStatus::MISSING: return status_code::kNotFound;
        case ToolStatus::OUT_OF_VOLUME: return status_code::kOverflow;
        case ToolStatus::STALE: return status_code::kTimeOut;
        case ToolStatus::AMBIGUOUS:
        case ToolStatus::BAD_FIT: return status_code::kUnknownError;
    }
    return status_code::kUnknownError;
}

int statusCode(CameraStatus s) {
    switch (s) {
        case CameraStatus::OK: return status_code::kOk;
        case CameraStatus::BLOCKED: return status_code::kDisabled;
        case CameraStatus::MISSING: return status_code::kNotPresent;
        case CameraStatus::DESYNC: return status_code::kUnknownError;
    }
    return status_code::kUnknownError;
}

std::string peerName(const sockaddr_in& a) {
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
    return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }

}  // namespace

std::optional<std::string> interfaceAddress(const std::string& interface_name) {
    ifaddrs* list = nullptr;
    if (getifaddrs(&list) != 0) return std::nullopt;
    std::optional<std::string> found;
    for (ifaddrs* i = list; i; i = i->ifa_next) {
        if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET || interface_name != i->ifa_name) continue;
        char buf[INET_ADDRSTRLEN] = {};
        inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, buf, sizeof buf);
        found = buf;
        break;
    }
    freeifaddrs(list);
    return found;
}

struct Server::Impl {
    ServerOptions options;
    std::vector<std::string> tools;
    int listen_fd = -1;
    int wake_fd = -1;
    std::thread thread;
    std::atomic<bool> quit{false};

    mutable std::mutex mutex;  // guards everything below
    std::vector<std::unique_ptr<Connection>> clients;
    std::map<std::string, std::shared_ptr<const std::string>> status_snapshot;  // device -> latest STATUS
    std::map<std::string, ToolStatus> last_tool;
    std::map<std::string, CameraStatus> last_camera;
    std::uint64_t next_client_id = 1;
    std::uint32_t next_message_id = 1;
    std::uint64_t frames_published = 0, connections = 0, disconnections = 0, refused = 0;
    std::uint64_t gone_sent = 0, gone_dropped = 0;

    void wake() const {
        const std::uint64_t one = 1;
        // Non-blocking eventfd: a full counter only means the thread is already woken.
        [[maybe_unused]] const auto r = ::write(wake_fd, &one, sizeof one);
    }

    // Appends under the lock; drops the oldest frame that is not being written when full.
    void enqueue(Connection& c, const Packet& p) {
        c.queue.push_back(p);
        std::size_t frames = 0;
        for (const auto& q : c.queue) frames += q.is_frame ? 1 : 0;
        const std::size_t cap_status = options.queue_frames + 256;
        while (frames > options.queue_frames || c.queue.size() > cap_status + options.queue_frames) {
            const std::size_t start = (c.sending || c.offset > 0) ? 1 : 0;
            bool dropped = false;
            const bool want_frame = frames > options.queue_frames;
            for (std::size_t i = start; i < c.queue.size(); ++i) {
                if (!want_frame || c.queue[i].is_frame) {
                    if (c.queue[i].is_frame) {
                        --frames;
                        ++c.stats.frames_dropped;
                    }
                    c.queue.erase(c.queue.begin() + static_cast<std::ptrdiff_t>(i));
                    dropped = true;
                    break;
                }
            }
            if (!dropped) break;
        }
        c.stats.queued = c.queue.size();
    }

    void acceptClients() {
        for (;;) {
            sockaddr_in peer{};
            socklen_t len = sizeof peer;
            const int fd = ::accept4(listen_fd, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
            if (fd < 0) return;  // EAGAIN, or a client that vanished before accept
            const std::lock_guard<std::mutex> lock(mutex);
            if (clients.size() >= options.max_clients) {
                ::close(fd);
                ++refused;
                continue;
            }
            const int one = 1;
            ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            if (options.send_buffer_bytes > 0) {
                ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes, sizeof options.send_buffer_bytes);
            }
            auto c = std::make_unique<Connection>();
            c->fd = fd;
            c->stats.id = next_client_id++;
            c->stats.peer = peerName(peer);
            for (const auto& [device, bytes] : status_snapshot) enqueue(*c, {bytes, false});
            clients.push_back(std::move(c));
            ++connections;
        }
    }

    // Writes as much of the client's queue as the socket takes. Returns false when the client is gone.
    bool flush(Connection& c) {
        for (;;) {
            std::shared_ptr<const std::string> bytes;
            std::size_t offset = 0;
            {
                const std::lock_guard<std::mutex> lock(mutex);
                if (c.queue.empty()) return true;
                bytes = c.queue.front().bytes;
                offset = c.offset;
                c.sending = true;
            }
            const ssize_t n = ::send(c.fd, bytes->data() + offset, bytes->size() - offset, MSG_NOSIGNAL | MSG_DONTWAIT);
            const std::lock_guard<std::mutex> lock(mutex);
            c.sending = false;
            if (n < 0) {
                if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
                return false;
            }
            c.stats.bytes_sent += static_cast<std::uint64_t>(n);
            c.offset += static_cast<std::size_t>(n);
            if (c.offset >= bytes->size()) {
                if (c.queue.front().is_frame) ++c.stats.frames_sent;
                else ++c.stats.status_sent;
                c.queue.pop_front();
                c.offset = 0;
                c.stats.queued = c.queue.size();
            } else {
                return true;  // the socket buffer is full
            }
        }
    }

    // Reads and discards what a client sends; false when it closed the connection.
    static bool drain(Connection& c) {
        char buf[4096];
        for (;;) {
            const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
            if (n > 0) continue;
            if (n == 0) return false;
            return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
        }
    }

    void removeClosed() {
        const std::lock_guard<std::mutex> lock(mutex);
        for (auto it = clients.begin(); it != clients.end();) {
            if ((*it)->closed) {
                gone_sent += (*it)->stats.frames_sent;
                gone_dropped += (*it)->stats.frames_dropped;
                ::close((*it)->fd);
                it = clients.erase(it);
                ++disconnections;
            } else {
                ++it;
            }
        }
    }

    void run() {
        std::vector<pollfd> fds;
        std::vector<Connection*> polled;
        while (!quit) {
            fds.clear();
            polled.clear();
            fds.push_back({listen_fd, POLLIN, 0});
            fds.push_back({wake_fd, POLLIN, 0});
            {
                const std::lock_guard<std::mutex> lock(mutex);
                for (auto& c : clients) {
                    fds.push_back({c->fd, static_cast<short>(POLLIN | (c->queue.empty() ? 0 : POLLOUT)), 0});
                    polled.push_back(c.get());
                }
            }
            const int r = ::poll(fds.data(), fds.size(), 200);
            if (r < 0 && errno != EINTR) break;
            if (fds[1].revents & POLLIN) {
                std::uint64_t v = 0;
                [[maybe_unused]] const auto n = ::read(wake_fd, &v, sizeof v);
            }
            for (std::size_t i = 0; i < polled.size(); ++i) {
                Connection& c = *polled[i];
                const short ev = fds[i + 2].revents;
                if ((ev & (POLLERR | POLLNVAL)) || ((ev & POLLIN) && !drain(c)) || ((ev & POLLHUP) && !(ev & POLLIN))) {
                    c.closed = true;
                    continue;
                }
                if (!flush(c)) c.closed = true;
            }
            removeClosed();
            if (fds[0].revents & POLLIN) acceptClients();
        }
    }
};

Server::Server(ServerOptions options, std::vector<std::string> tools) : options_(std::move(options)) {
    if (options_.header_version != 1 && options_.header_version != 2) {
        throw std::invalid_argument("header_version must be 1 (OpenIGTLink v2) or 2 (v3 with metadata)");
    }
    if (options_.queue_frames < 1) throw std::invalid_argument("queue_frames must be at least 1");
    if (options_.tracker_name.empty()) throw std::invalid_argument("tracker_name must not be empty");
    if (!options_.reference_tool.empty() &&
        std::find(tools.begin(), tools.end(), options_.reference_tool) == tools.end()) {
        throw std::invalid_argument("reference tool '" + options_.reference_tool + "' is not one of the site's tools");
    }
    if (options_.tracker_name.size() > kMaxDeviceName) {
        throw std::invalid_argument("tracker name '" + options_.tracker_name + "' is longer than 20 characters");
    }
    for (const auto& t : tools) {
        const std::string ref = options_.reference_tool.empty() || t == options_.reference_tool
                                    ? options_.tracker_name
                                    : options_.reference_tool;
        const std::string name = transformName(t, ref);
        if (name.size() > kMaxDeviceName) {
            throw std::invalid_argument("transform name '" + name + "' is longer than the 20 characters of an "
                                        "OpenIGTLink device name; shorten the tool name or the tracker name");
        }
    }
    impl_ = std::make_unique<Impl>();
    impl_->options = options_;
    impl_->tools = std::move(tools);
}

Server::~Server() { stop(); }

void Server::start() {
    if (running_) return;
    std::string address = options_.address;
    if (!options_.interface_name.empty()) {
        const auto a = interfaceAddress(options_.interface_name);
        if (!a) throw std::runtime_error("network interface '" + options_.interface_name + "' has no IPv4 address");
        address = *a;
    }
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(options_.port);
    if (::inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1) {
        throw std::runtime_error("'" + address + "' is not an IPv4 address");
    }
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(errnoText("socket"));
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        const std::string e = errnoText("cannot bind " + address + ":" + std::to_string(options_.port));
        ::close(fd);
        throw std::runtime_error(e);
    }
    if (::listen(fd, 16) != 0) {
        const std::string e = errnoText("listen");
        ::close(fd);
        throw std::runtime_error(e);
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
    bound_port_ = ntohs(bound.sin_port);
    bound_address_ = address;
    impl_->listen_fd = fd;
    impl_->wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (impl_->wake_fd < 0) {
        ::close(fd);
        throw std::runtime_error(errnoText("eventfd"));
    }
    impl_->quit = false;
    impl_->thread = std::thread([this] { impl_->run(); });
    running_ = true;
}

void Server::stop() {
    if (!running_) return;
    impl_->quit = true;
    impl_->wake();
    if (impl_->thread.joinable()) impl_->thread.join();
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    for (auto& c : impl_->clients) {
        impl_->gone_sent += c->stats.frames_sent;
        impl_->gone_dropped += c->stats.frames_dropped;
        ::close(c->fd);
        ++impl_->disconnections;
    }
    impl_->clients.clear();
    ::close(impl_->listen_fd);
    ::close(impl_->wake_fd);
    impl_->listen_fd = impl_->wake_fd = -1;
    running_ = false;
}

void Server::publish(const TrackingFrame& frame) {
    if (!running_) return;
    auto& s = *impl_;
    const auto steady_now = SteadyClock::now();
    const auto system_now = std::chrono::system_clock::now();
    SystemTime when = system_now;
    if (frame.timestamp.time.time_since_epoch().count() != 0 && frame.timestamp.time <= steady_now) {
        when = system_now - std::chrono::duration_cast<std::chrono::system_clock::duration>(steady_now - frame.timestamp.time);
    }
    const int hv = options_.header_version;
    const std::string frame_number = std::to_string(frame.timestamp.frame_index);

    std::uint32_t id = 0;
    {
        const std::lock_guard<std::mutex> lock(s.mutex);
        id = s.next_message_id;
        s.next_message_id += static_cast<std::uint32_t>(frame.tools.size() + frame.cameras.size() + 2);
    }

    // STATUS for every change (the snapshot and last statuses are only touched on this thread, but
    // the snapshot is read by the I/O thread when a client connects, so it is written under the lock).
    std::vector<std::pair<std::string, std::shared_ptr<const std::string>>> statuses;
    const auto poses = relativePoses(frame, options_.reference_tool, options_.tracker_name);
    if (options_.send_status) {
        for (std::size_t i = 0; i < frame.tools.size(); ++i) {
            const auto& t = frame.tools[i];
            const auto last = s.last_tool.find(t.name);
            if (last != s.last_tool.end() && last->second == t.status) continue;
            s.last_tool[t.name] = t.status;
            const std::string device = poses[i].name;
            StatusContent c{statusCode(t.status), 0, std::string(toString(t.status)),
                            "tool " + t.name + ": " + std::string(toString(t.status))};
            MetaData meta{{"Subject", "tool"},
                          {"Name", t.name},
                          {"ToolStatus", std::string(toString(t.status))},
                          {"TransformStatus", std::string(toString(plusStatusOf(t.status)))},
                          {"FrameNumber", frame_number}};
            statuses.emplace_back(device, std::make_shared<const std::string>(encodeStatus(device, c, when, meta, hv, id++)));
        }
        for (const auto& [cam, status] : frame.cameras) {
            const auto last = s.last_camera.find(cam);
            if (last != s.last_camera.end() && last->second == status) continue;
            s.last_camera[cam] = status;
            const std::string device = (cam + "Camera").substr(0, kMaxDeviceName);
            StatusContent c{statusCode(status), 0, std::string(toString(status)),
                            "camera " + cam + ": " + std::string(toString(status))};
            MetaData meta{{"Subject", "camera"},
                          {"Name", cam},
                          {"CameraStatus", std::string(toString(status))},
                          {"FrameNumber", frame_number}};
            statuses.emplace_back(device, std::make_shared<const std::string>(encodeStatus(device, c, when, meta, hv, id++)));
        }
    }

    std::string batch;
    std::vector<TrackingElement> elements;
    MetaData tdata_meta{{"FrameNumber", frame_number}};
    for (const auto& r : poses) {
        const bool valid = r.pose && isUsable(r.status);
        if (!r.pose || (!valid && !options_.send_invalid)) {
            tdata_meta[r.name + "TransformStatus"] = std::string(toString(plusStatusOf(r.status)));
            tdata_meta[r.name + "TransformValid"] = "false";
            continue;
        }
        const std::string plus = std::string(toString(plusStatusOf(r.status)));
        if (options_.send_transforms) {
            MetaData meta{{"TransformStatus", plus},
                          {"TransformValid", valid ? "true" : "false"},
                          {"ToolStatus", std::string(toString(r.status))},
                          {"FrameNumber", frame_number}};
            batch += encodeTransform(r.name, *r.pose, when, meta, hv, id++);
        }
        elements.push_back({r.name, 2, *r.pose});
        tdata_meta[r.name + "TransformStatus"] = plus;
        tdata_meta[r.name + "TransformValid"] = valid ? "true" : "false";
    }
    if (options_.send_tdata) batch += encodeTrackingData(options_.tracker_name, elements, when, tdata_meta, hv, id++);
    auto frame_bytes = std::make_shared<const std::string>(std::move(batch));

    {
        const std::lock_guard<std::mutex> lock(s.mutex);
        ++s.frames_published;
        for (const auto& [device, bytes] : statuses) s.status_snapshot[device] = bytes;
        for (auto& c : s.clients) {
            for (const auto& [device, bytes] : statuses) s.enqueue(*c, {bytes, false});
            if (!frame_bytes->empty()) s.enqueue(*c, {frame_bytes, true});
        }
    }
    s.wake();
}

ServerStats Server::stats() const {
    ServerStats st;
    st.port = bound_port_;
    st.address = bound_address_;
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    st.frames_published = impl_->frames_published;
    st.connections = impl_->connections;
    st.disconnections = impl_->disconnections;
    st.refused = impl_->refused;
    st.frames_sent = impl_->gone_sent;
    st.frames_dropped = impl_->gone_dropped;
    for (const auto& c : impl_->clients) {
        st.clients.push_back(c->stats);
        st.frames_sent += c->stats.frames_sent;
        st.frames_dropped += c->stats.frames_dropped;
    }
    return st;
}

std::string Server::statusLine() const {
    const auto st = stats();
    std::ostringstream o;
    o << "OpenIGTLink " << st.address << ":" << st.port << ": " << st.clients.size() << " client"
      << (st.clients.size() == 1 ? "" : "s") << ", " << st.frames_published << " frames, " << st.frames_sent
      << " sent, " << st.frames_dropped << " dropped";
    for (const auto& c : st.clients) {
        if (c.frames_dropped > 0) o << "; " << c.peer << " dropped " << c.frames_dropped;
    }
    return o.str();
}

}  // namespace trident::igt
