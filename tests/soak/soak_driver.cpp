// Soak test of `trident run` with its two IGT sinks (docs/igt.md, "Soak").
//
//   soak_driver [--duration S] [--warmup S] [--rate HZ] [--trident BIN] [--site-template SITE] [--work DIR]
//               [--keep] [--max-rss-growth PCT|off]
//
// The site is resources/sites/simulator_igt.json with the rate set to HZ (300), the openigtlink_server on an
// ephemeral port (0) and the plus_recorder writing DIR/soak.mha; `trident run SITE --headless --json
// --duration S` runs it as a child process. The server's port is read from the JSON status lines. Every
// client is on loopback and bounded:
//   reading      two clients (trident::igt::Client) connected for the whole phase, and one that reconnects
//                (reads 3 s, closes, waits 0.5 s);
//   stalled      one raw socket connected for the whole phase and one that is replaced every 20 s, each with
//                a 4 KiB receive buffer, never read (the server drops their oldest frames once their queues
//                are full);
//   garbage      a raw socket every 0.3 s sending at most 17 KiB: random bytes, a header claiming a 1 TiB
//                body, valid STATUS messages, or a slow drip ending in a half-close;
//   churn        a raw socket every 0.2 s that closes at once (FIN), resets (SO_LINGER 0) or reads 0.1 s.
// At most 7 clients are connected at once (the server's default max_clients is 16).
//
// Timeline: the mix runs from the port's discovery to the end of warm-up, stops, and once the process's
// descriptor count is back to what it was before any client (or after 3 s) VmRSS and /proc/PID/fd are
// taken as the warm-up figures; the mix runs again until 6 s before the end, stops, and the end figures
// are taken the same way. VmRSS is also sampled once a second (max, slope; DIR/rss.csv).
//
// A reading client numbers what it receives by the FrameNumber metadata of each TDATA (the frame index of
// the TrackingFrame; the simulated tracker numbers its frames 0, 1, 2, ... and the server sends one TRANSFORM
// per usable tool, then the TDATA, for every frame). Per session: expected = last - first + 1 FrameNumber
// received, dropped = expected - received; a TDATA whose elements are not each preceded by the TRANSFORM
// of the same frame counts its missing TRANSFORMs.
//
// Targets, in the order they are checked; each one missed is named on stderr:
//   1. trident exits with 0 after logging "session ended after T s, N frames" (stderr);
//   2. rate: N / T is at least 98 % of HZ;
//   3. memory: VmRSS at the end is at most 5 % (PCT) above VmRSS at the end of warm-up; with "off" the growth is
//      reported only (sanitizer builds: ASan's quarantine grows VmRSS by tens of kB a frame, LeakSanitizer
//      checks leaks at trident's exit, target 1);
//   4. descriptors: /proc/PID/fd holds no more entries at the end than at the end of warm-up;
//   5. reading clients: each session received frames, none dropped, no TRANSFORM missing, no frame out of
//      order, no error (a closed connection or a malformed message);
//   6. recording: trident::igt::readSequence reads DIR/soak.mha, it holds N frames, and their FrameNumbers
//      follow each other.
// One JSON object with the figures goes to stdout, a progress line a minute and a summary to stderr.
// Exit status: 0 every target met, 1 one missed, 2 bad usage, 3 the soak could not be set up (no port).
// The work folder is removed on success unless --keep; it is kept (and named) when a target is missed.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "trident/igt/client.hpp"
#include "trident/igt/igtl_codec.hpp"
#include "trident/igt/sequence_file.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr int kExitMissed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitSetup = 3;

struct Options {
    double duration_s = 60.0;
    std::optional<double> warmup_s;  // default: a quarter of the duration, 10 to 120 s
    double rate_hz = 300.0;
    std::string trident = TRIDENT_BIN;
    fs::path site_template = fs::path(TRIDENT_SOURCE_DIR) / "resources/sites/simulator_igt.json";
    fs::path work;
    bool keep = false;
    std::optional<double> max_rss_growth_percent = 5.0;  // nullopt: reported, not checked (--max-rss-growth off)
    double min_rate_fraction = 0.98;
};

constexpr double kTailS = 6.0;     // the mix stops this long before trident's --duration ends
constexpr double kSettleS = 3.0;   // longest wait for the server to let go of the clients' descriptors

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Sleeps until `until` or until `stop` is set, in steps of at most 50 ms; false when stopped.
bool sleepUntil(Clock::time_point until, const std::atomic<bool>& stop) {
    while (!stop && Clock::now() < until) {
        std::this_thread::sleep_for(std::min<Clock::duration>(50ms, until - Clock::now()));
    }
    return !stop;
}

// ---------------------------------------------------------------------------------------------------------
// The site

// simulator_igt.json at `rate_hz`, its server on port 0, its recorder writing `recording`, its tools by
// absolute path, its session log in `work`/logs.
fs::path writeSite(const Options& o, const fs::path& recording) {
    std::ifstream in(o.site_template);
    if (!in) throw std::runtime_error(o.site_template.string() + ": cannot read the site template");
    json site = json::parse(in);
    site["site"] = "soak: " + site.value("site", std::string("simulator_igt"));
    site.at("tracker").at("params")["rate_hz"] = o.rate_hz;
    bool server = false, recorder = false;
    for (auto& sink : site.at("sinks")) {
        if (sink.at("plugin") == "openigtlink_server") {
            sink["params"]["port"] = 0;
            server = true;
        } else if (sink.at("plugin") == "plus_recorder") {
            sink["params"]["file"] = recording.string();
            sink["params"]["overwrite"] = true;
            recorder = true;
        }
    }
    if (!server || !recorder) {
        throw std::runtime_error(o.site_template.string() +
                                 ": expected an openigtlink_server and a plus_recorder sink");
    }
    for (auto& tool : site.at("tools")) {
        const fs::path p = tool.get<std::string>();
        if (p.is_relative()) tool = fs::weakly_canonical(o.site_template.parent_path() / p).string();
    }
    site["logging"]["dir"] = (o.work / "logs").string();
    const fs::path file = o.work / "soak_site.json";
    std::ofstream(file) << site.dump(2) << "\n";
    return file;
}

// ---------------------------------------------------------------------------------------------------------
// The child process and its status lines

class Trident {
public:
    Trident(const Options& o, const fs::path& site) : stderr_file_(o.work / "trident.stderr") {
        int out[2];
        if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
        posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                         0644);
        std::vector<std::string> args{o.trident, "run", site.string(), "--headless", "--json", "--duration",
                                      std::to_string(o.duration_s)};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        const int r = ::posix_spawn(&pid_, o.trident.c_str(), &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        ::close(out[1]);
        if (r != 0) {
            ::close(out[0]);
            throw std::runtime_error("cannot start " + o.trident + ": " + std::strerror(r));
        }
        started_ = Clock::now();
        reader_ = std::thread([this, fd = out[0]] { readStatusLines(fd); });
    }
    ~Trident() {
        if (!exit_code_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
        if (reader_.joinable()) reader_.join();
    }
    Trident(const Trident&) = delete;
    Trident& operator=(const Trident&) = delete;

    pid_t pid() const { return pid_; }
    Clock::time_point started() const { return started_; }

    // The server's port, once a status line names it; nullopt after `timeout` or when trident ended first.
    std::optional<std::uint16_t> waitForPort(std::chrono::seconds timeout) {
        std::unique_lock lock(mutex_);
        changed_.wait_for(lock, timeout, [this] { return port_ != 0 || stdout_closed_; });
        if (port_ == 0) return std::nullopt;
        return port_;
    }

    // Waits for the exit (SIGKILL after `timeout`); the exit code, or 128 + signal.
    int wait(std::chrono::seconds timeout) {
        const auto deadline = Clock::now() + timeout;
        int status = 0;
        pid_t r = 0;
        while ((r = ::waitpid(pid_, &status, WNOHANG)) == 0 && Clock::now() < deadline) {
            std::this_thread::sleep_for(50ms);
        }
        if (r == 0) {
            std::cerr << "soak: trident did not exit " << timeout.count() << " s after its duration; killed\n";
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, &status, 0);
        }
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        if (reader_.joinable()) reader_.join();
        return *exit_code_;
    }

    // True once trident closed its stdout (it exited).
    bool ended() const {
        std::lock_guard lock(mutex_);
        return stdout_closed_;
    }

    struct Status {
        std::uint64_t frames = 0;  // of the last status line
        double t_s = 0.0;
        double min_rate_hz = 0.0;  // lowest 1 s rate after the first 2 s (0: none yet)
        std::string server_line, recorder_line;
        std::size_t lines = 0;
    };
    Status status() const {
        std::lock_guard lock(mutex_);
        return status_;
    }

    // "session ended after T s, N frames" from trident's log on stderr.
    std::optional<std::pair<double, std::uint64_t>> sessionEnd() const {
        std::ifstream in(stderr_file_);
        const std::string key = "session ended after ";
        std::optional<std::pair<double, std::uint64_t>> found;
        for (std::string line; std::getline(in, line);) {
            const auto at = line.find(key);
            if (at == std::string::npos) continue;
            double t = 0;
            unsigned long long n = 0;
            if (std::sscanf(line.c_str() + at + key.size(), "%lf s, %llu frames", &t, &n) == 2) found = {{t, n}};
        }
        return found;
    }
    const fs::path& stderrFile() const { return stderr_file_; }

private:
    void readStatusLines(int fd) {
        FILE* in = ::fdopen(fd, "r");
        char* buf = nullptr;
        std::size_t cap = 0;
        while (in && ::getline(&buf, &cap, in) > 0) {
            const auto j = json::parse(buf, nullptr, false);
            if (j.is_discarded() || !j.is_object()) continue;
            std::lock_guard lock(mutex_);
            onStatus(j);
            changed_.notify_all();
        }
        std::free(buf);
        if (in) std::fclose(in);
        std::lock_guard lock(mutex_);
        stdout_closed_ = true;
        changed_.notify_all();
    }

    void onStatus(const json& j) {
        ++status_.lines;
        status_.frames = j.value("frames", std::uint64_t{0});
        status_.t_s = j.value("t_s", 0.0);
        const double rate = j.value("frame_rate_hz", 0.0);
        if (status_.t_s > 2.0 && (status_.min_rate_hz == 0.0 || rate < status_.min_rate_hz)) status_.min_rate_hz = rate;
        if (!j.contains("sinks")) return;
        const auto& sinks = j.at("sinks");
        if (sinks.contains("openigtlink_server")) {
            status_.server_line = sinks.at("openigtlink_server").get<std::string>();
        }
        if (sinks.contains("plus_recorder")) status_.recorder_line = sinks.at("plus_recorder").get<std::string>();
        // "OpenIGTLink 127.0.0.1:PORT: ..."
        const std::string& s = status_.server_line;
        const std::string prefix = "OpenIGTLink ";
        if (port_ == 0 && s.rfind(prefix, 0) == 0) {
            const auto colon = s.find(':', prefix.size());
            if (colon != std::string::npos) port_ = static_cast<std::uint16_t>(std::atoi(s.c_str() + colon + 1));
        }
    }

    fs::path stderr_file_;
    pid_t pid_ = -1;
    Clock::time_point started_;
    std::thread reader_;
    std::optional<int> exit_code_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::uint16_t port_ = 0;
    bool stdout_closed_ = false;
    Status status_;
};

// ---------------------------------------------------------------------------------------------------------
// /proc

// A "Key:   123 kB" field of /proc/PID/status (VmRSS, RssAnon), or -1.
long statusKb(pid_t pid, const std::string& key = "VmRSS") {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind(key + ":", 0) == 0) return std::atol(line.c_str() + key.size() + 1);
    }
    return -1;
}
long rssKb(pid_t pid) { return statusKb(pid); }

// Entries of /proc/PID/fd by kind (socket, pipe, anon_inode, file) and in all ("total"); total -1 when unreadable.
std::map<std::string, long> fdCounts(pid_t pid) {
    std::map<std::string, long> counts{{"total", 0}};
    std::error_code ec;
    const fs::path dir = "/proc/" + std::to_string(pid) + "/fd";
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string target = fs::read_symlink(e.path(), ec).string();
        const std::string kind = target.rfind("socket:", 0) == 0       ? "socket"
                                 : target.rfind("pipe:", 0) == 0       ? "pipe"
                                 : target.rfind("anon_inode:", 0) == 0 ? "anon_inode"
                                                                       : "file";
        ++counts[kind];
        ++counts["total"];
    }
    if (ec) counts["total"] = -1;
    return counts;
}

// VmRSS once a second, from `since`.
class RssSampler {
public:
    RssSampler(pid_t pid) : thread_([this, pid] {
        const auto t0 = Clock::now();
        for (auto next = t0; !stop_; next += 1s) {
            const long kb = rssKb(pid);
            if (kb > 0) {
                std::lock_guard lock(mutex_);
                samples_.emplace_back(secondsSince(t0), kb);
            }
            sleepUntil(next + 1s, stop_);
        }
    }) {}
    ~RssSampler() {
        stop_ = true;
        thread_.join();
    }
    RssSampler(const RssSampler&) = delete;
    RssSampler& operator=(const RssSampler&) = delete;

    std::vector<std::pair<double, long>> samples() const {
        std::lock_guard lock(mutex_);
        return samples_;
    }

private:
    std::atomic<bool> stop_{false};
    mutable std::mutex mutex_;
    std::vector<std::pair<double, long>> samples_;
    std::thread thread_;
};

// Least-squares slope of the samples at or after `from_s`, kB per minute (0 with fewer than 2).
double slopeKbPerMin(const std::vector<std::pair<double, long>>& samples, double from_s) {
    double n = 0, st = 0, sk = 0, stt = 0, stk = 0;
    for (const auto& [t, kb] : samples) {
        if (t < from_s) continue;
        n += 1;
        st += t;
        sk += static_cast<double>(kb);
        stt += t * t;
        stk += t * static_cast<double>(kb);
    }
    const double d = n * stt - st * st;
    return n >= 2 && d > 0 ? 60.0 * (n * stk - st * sk) / d : 0.0;
}

// ---------------------------------------------------------------------------------------------------------
// Raw sockets

// A blocking loopback TCP socket connected to `port` (connect bounded by 2 s), or -1.
int rawConnect(std::uint16_t port, int receive_buffer_bytes = 0) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return -1;
    if (receive_buffer_bytes > 0) {
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    int r = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    if (r != 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        int err = 0;
        socklen_t len = sizeof err;
        r = ::poll(&p, 1, 2000) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0 ? 0 : -1;
    }
    if (r != 0) {
        ::close(fd);
        return -1;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    return fd;
}

// Sends what the socket takes without blocking; the bytes sent.
std::size_t sendSome(int fd, const std::string& bytes) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
}

// Reads and discards for `how_long`; the bytes read.
std::size_t readFor(int fd, std::chrono::milliseconds how_long) {
    const auto until = Clock::now() + how_long;
    std::size_t total = 0;
    char buf[16384];
    while (Clock::now() < until) {
        pollfd p{fd, POLLIN, 0};
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
        if (::poll(&p, 1, static_cast<int>(std::max<long>(1, left))) != 1) continue;
        const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n <= 0) break;
        total += static_cast<std::size_t>(n);
    }
    return total;
}

void resetAndClose(int fd) {
    const linger l{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
    ::close(fd);
}

// ---------------------------------------------------------------------------------------------------------
// Reading clients

struct ReaderFigures {
    std::string name;
    std::uint64_t sessions = 0;
    std::uint64_t frames_received = 0;
    std::uint64_t frames_expected = 0;
    std::uint64_t transforms_received = 0;
    std::uint64_t transforms_missing = 0;
    std::uint64_t status_received = 0;
    std::uint64_t out_of_order = 0;
    std::uint64_t empty_sessions = 0;  // sessions that received no frame
    std::vector<std::string> errors;
    std::uint64_t dropped() const { return frames_expected - std::min(frames_expected, frames_received); }
};

ReaderFigures named(std::string name) {
    ReaderFigures f;
    f.name = std::move(name);
    return f;
}

// One connection of a reading client: reads until `until` or `stop`, counting by FrameNumber.
void readSession(std::uint16_t port, Clock::time_point until, const std::atomic<bool>& stop, ReaderFigures& f) {
    trident::igt::Client client;
    std::optional<std::uint64_t> first, last;
    std::uint64_t frames = 0;
    std::optional<std::uint64_t> transforms_of;  // the FrameNumber of the TRANSFORMs counted in `transforms`
    std::uint64_t transforms = 0;
    ++f.sessions;
    try {
        client.connect("127.0.0.1", port, 2000ms);
        while (!stop && Clock::now() < until) {
            const auto m = client.receive(100ms);
            if (!m) continue;
            if (m->type == "STATUS") {
                ++f.status_received;
                continue;
            }
            if (m->type != "TRANSFORM" && m->type != "TDATA") continue;
            const std::uint64_t number = std::stoull(m->meta.at("FrameNumber"));
            if (m->type == "TRANSFORM") {
                ++f.transforms_received;
                if (transforms_of != number) transforms = 0;
                transforms_of = number;
                ++transforms;
                continue;
            }
            const std::uint64_t got = transforms_of == number ? transforms : 0;
            if (got < m->tracking.size()) f.transforms_missing += m->tracking.size() - got;
            transforms = 0;
            if (last && number <= *last) {
                ++f.out_of_order;
                continue;
            }
            if (!first) first = number;
            last = number;
            ++frames;
        }
    } catch (const std::exception& e) {
        if (f.errors.size() < 10) f.errors.push_back(e.what());
    }
    f.frames_received += frames;
    if (first) f.frames_expected += *last - *first + 1;
    else ++f.empty_sessions;
}

// ---------------------------------------------------------------------------------------------------------
// The client mix

struct MixFigures {
    std::vector<ReaderFigures> readers = {named("steady-1"), named("steady-2"), named("reconnecting")};
    std::uint64_t stalled = 0;  // stalled connections made
    std::uint64_t garbage = 0;  // garbage connections made
    std::uint64_t garbage_bytes = 0;
    std::uint64_t churn = 0;          // churn connections made
    std::uint64_t connect_failures = 0;  // raw connections the server did not accept
};

class Mix {
public:
    Mix(std::uint16_t port, MixFigures& figures) : port_(port), f_(figures) {}
    ~Mix() { stop(); }
    Mix(const Mix&) = delete;
    Mix& operator=(const Mix&) = delete;

    void start() {
        stop_ = false;
        const auto forever = Clock::time_point::max();
        threads_.emplace_back([this, forever] { readSession(port_, forever, stop_, f_.readers[0]); });
        threads_.emplace_back([this, forever] { readSession(port_, forever, stop_, f_.readers[1]); });
        threads_.emplace_back([this] { reconnectingReader(); });
        threads_.emplace_back([this] { stalledClients(); });
        threads_.emplace_back([this] { garbageClients(); });
        threads_.emplace_back([this] { churnClients(); });
    }
    void stop() {
        stop_ = true;
        for (auto& t : threads_) t.join();
        threads_.clear();
        f_.connect_failures += connect_failures_.exchange(0);
    }

private:
    void reconnectingReader() {
        while (!stop_) {
            readSession(port_, Clock::now() + 3s, stop_, f_.readers[2]);
            sleepUntil(Clock::now() + 500ms, stop_);
        }
    }

    int connectCounted(int receive_buffer_bytes = 0) {
        const int fd = rawConnect(port_, receive_buffer_bytes);
        if (fd < 0) ++connect_failures_;
        return fd;
    }

    // One connection held for the whole phase, one replaced every 20 s; neither ever reads.
    void stalledClients() {
        const int held = connectCounted(4096);
        if (held >= 0) ++f_.stalled;
        while (!stop_) {
            const int fd = connectCounted(4096);
            if (fd >= 0) ++f_.stalled;
            sleepUntil(Clock::now() + 20s, stop_);
            if (fd >= 0) ::close(fd);
        }
        if (held >= 0) ::close(held);
    }

    void garbageClients() {
        std::mt19937 rng(7);
        for (std::uint64_t k = 0; !stop_; ++k) {
            const int fd = connectCounted();
            if (fd >= 0) {
                ++f_.garbage;
                f_.garbage_bytes += sendGarbage(fd, k % 4, rng);
                ::close(fd);
            }
            sleepUntil(Clock::now() + 300ms, stop_);
        }
    }

    // 0: 1 to 16 KiB of random bytes; 1: a version-2 TRANSFORM header claiming a 1 TiB body, then 1 KiB;
    // 2: ten valid STATUS messages; 3: 64 bytes every 50 ms for 1 s, then a half-close. The bytes sent.
    std::size_t sendGarbage(int fd, std::uint64_t kind, std::mt19937& rng) {
        auto random = [&](std::size_t n) {
            std::string s(n, '\0');
            for (auto& c : s) c = static_cast<char>(rng() & 0xFF);
            return s;
        };
        std::size_t sent = 0;
        if (kind == 0) {
            sent += sendSome(fd, random(1024 + rng() % (15 * 1024)));
        } else if (kind == 1) {
            std::string header(trident::igt::kHeaderSize, '\0');
            header[1] = 2;                                    // version 2
            std::memcpy(&header[2], "TRANSFORM", 9);          // type
            std::memcpy(&header[14], "soakGarbage", 11);      // device name
            for (int b = 0; b < 8; ++b) {                      // BODY_SIZE = 2^40, big endian
                header[42 + static_cast<std::size_t>(b)] = static_cast<char>(((1ULL << 40) >> (8 * (7 - b))) & 0xFF);
            }
            sent += sendSome(fd, header + random(1024));
        } else if (kind == 2) {
            std::string messages;
            const trident::igt::StatusContent status{trident::igt::status_code::kOk, 0, "OK", "soak client"};
            for (int i = 0; i < 10; ++i) {
                messages += trident::igt::encodeStatus("soakClient", status, std::chrono::system_clock::now(),
                                                       {{"Soak", std::to_string(i)}}, 2, static_cast<std::uint32_t>(i));
            }
            sent += sendSome(fd, messages);
        } else {
            for (int i = 0; i < 20 && !stop_; ++i) {
                sent += sendSome(fd, random(64));
                std::this_thread::sleep_for(50ms);
            }
            ::shutdown(fd, SHUT_WR);
            readFor(fd, 100ms);
        }
        return sent;
    }

    void churnClients() {
        for (std::uint64_t k = 0; !stop_; ++k) {
            const int fd = connectCounted();
            if (fd >= 0) {
                ++f_.churn;
                if (k % 3 == 0) ::close(fd);
                else if (k % 3 == 1) resetAndClose(fd);
                else {
                    readFor(fd, 100ms);
                    ::close(fd);
                }
            }
            sleepUntil(Clock::now() + 200ms, stop_);
        }
    }

    std::uint16_t port_;
    MixFigures& f_;
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> connect_failures_{0};
    std::vector<std::thread> threads_;
};

// ---------------------------------------------------------------------------------------------------------
// Sampling points and the recording

struct Point {
    double t_s = 0.0;  // since trident started
    long rss_kb = -1;
    long anon_kb = -1;  // RssAnon: the heap and other anonymous memory, without the libraries' pages
    std::map<std::string, long> fds;
};

Point pointNow(const Trident& trident) {
    const pid_t pid = trident.pid();
    return {secondsSince(trident.started()), rssKb(pid), statusKb(pid, "RssAnon"), fdCounts(pid)};
}

// Once the process holds no more descriptors than `baseline` (its count before any client), or after
// kSettleS: VmRSS and the descriptors.
Point settledPoint(const Trident& trident, long baseline) {
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kSettleS));
    while (Clock::now() < deadline && fdCounts(trident.pid()).at("total") > baseline) std::this_thread::sleep_for(50ms);
    std::this_thread::sleep_for(200ms);
    return pointNow(trident);
}

struct Recording {
    bool readable = false;
    std::uint64_t frames = 0;
    bool numbers_consecutive = false;
    std::string error;
};

Recording readRecording(const fs::path& file) {
    Recording r;
    try {
        const auto seq = trident::igt::readSequence(file);
        r.readable = true;
        r.frames = seq.frames.size();
        r.numbers_consecutive = true;
        for (std::size_t i = 0; i < seq.frames.size(); ++i) {
            const auto& n = seq.frames[i].frame_number;
            if (!n || !seq.frames[0].frame_number || *n != *seq.frames[0].frame_number + i) {
                r.numbers_consecutive = false;
                r.error = "frame " + std::to_string(i) + " (line " + std::to_string(seq.frames[i].line) +
                          ") has FrameNumber " + (n ? std::to_string(*n) : std::string("none"));
                break;
            }
        }
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    return r;
}

// "... N frames, M sent, D dropped ..." of the server's status line.
json serverFigures(const std::string& line) {
    unsigned long long frames = 0, sent = 0, dropped = 0;
    const auto at = line.find(" frames, ");
    if (at == std::string::npos) return json::object();
    auto start = line.rfind(' ', at - 1);
    if (std::sscanf(line.c_str() + start + 1, "%llu frames, %llu sent, %llu dropped", &frames, &sent, &dropped) != 3) {
        return json::object();
    }
    return {{"frames_published", frames}, {"frames_sent", sent}, {"frames_dropped", dropped}};
}

// ---------------------------------------------------------------------------------------------------------

std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--duration") o.duration_s = std::stod(value());
        else if (a == "--warmup") o.warmup_s = std::stod(value());
        else if (a == "--rate") o.rate_hz = std::stod(value());
        else if (a == "--trident") o.trident = value();
        else if (a == "--site-template") o.site_template = value();
        else if (a == "--work") o.work = value();
        else if (a == "--keep") o.keep = true;
        else if (a == "--max-rss-growth") {
            const std::string v = value();
            o.max_rss_growth_percent = v == "off" ? std::nullopt : std::optional<double>(std::stod(v));
        }
        else if (a == "-h" || a == "--help") return std::nullopt;
        else throw std::invalid_argument("unknown option " + a);
    }
    if (!o.warmup_s) o.warmup_s = std::clamp(o.duration_s / 4.0, 10.0, 120.0);
    if (o.rate_hz <= 0) throw std::invalid_argument("--rate must be positive");
    if (*o.warmup_s < 1 || o.duration_s < *o.warmup_s + kTailS + 2 * kSettleS + 5) {
        std::ostringstream m;
        m << "--duration must exceed the warm-up (" << *o.warmup_s << " s) by at least " << kTailS + 2 * kSettleS + 5
          << " s";
        throw std::invalid_argument(m.str());
    }
    return o;
}

fs::path makeWorkFolder() {
    std::string pattern = (fs::temp_directory_path() / "trident-soak-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error(std::string("mkdtemp: ") + std::strerror(errno));
    return pattern;
}

json readerJson(const ReaderFigures& r) {
    return {{"name", r.name},
            {"sessions", r.sessions},
            {"frames_received", r.frames_received},
            {"frames_expected", r.frames_expected},
            {"dropped", r.dropped()},
            {"transforms_received", r.transforms_received},
            {"transforms_missing", r.transforms_missing},
            {"status_received", r.status_received},
            {"out_of_order", r.out_of_order},
            {"empty_sessions", r.empty_sessions},
            {"errors", r.errors}};
}

json fdsJson(const std::map<std::string, long>& fds) {
    json j = json::object();
    for (const auto& [k, v] : fds) j[k] = v;
    return j;
}

// Everything measured in one soak.
struct Results {
    Point start, warm, end;  // before any client, after warm-up, at the end (both with every client gone)
    std::vector<std::pair<double, long>> samples;  // VmRSS once a second
    MixFigures mix;
    json server_after_warmup;
    std::string server_end_line;
    int exit_code = -1;
    std::optional<std::pair<double, std::uint64_t>> session_end;  // trident's "session ended after T s, N frames"
    Trident::Status status;                                        // of its last status line
    fs::path recording_file, stderr_file;
    Recording recording;

    std::uint64_t frames() const { return session_end ? session_end->second : status.frames; }
    double durationS() const { return session_end ? session_end->first : status.t_s; }
    double rateHz() const { return durationS() > 0 ? static_cast<double>(frames()) / durationS() : 0.0; }
    double growthPercent() const {
        const auto kb = [](long v) { return static_cast<double>(v); };
        return warm.rss_kb > 0 ? 100.0 * kb(end.rss_kb - warm.rss_kb) / kb(warm.rss_kb) : 0.0;
    }
    // The growth per frame processed between the two points (a writer keeping 8 bytes a frame: 8).
    double growthBytesPerFrame(double rate_hz) const {
        const double frames_between = rate_hz * (end.t_s - warm.t_s);
        return frames_between > 0 ? 1024.0 * static_cast<double>(end.rss_kb - warm.rss_kb) / frames_between : 0.0;
    }
};

// Starts trident, runs the mix through warm-up and the rest, takes the two points, waits for the exit and reads
// the recording. nullopt when trident names no port within 60 s.
std::optional<Results> runSoak(const Options& o) {
    Results r;
    r.recording_file = o.work / "soak.mha";
    const fs::path site = writeSite(o, r.recording_file);
    Trident trident(o, site);
    r.stderr_file = trident.stderrFile();
    const auto port = trident.waitForPort(60s);
    if (!port) {
        std::cerr << "soak: trident named no OpenIGTLink port within 60 s; its log: " << r.stderr_file.string() << "\n";
        trident.wait(std::chrono::seconds(static_cast<long>(o.duration_s) + 60));
        return std::nullopt;
    }
    RssSampler sampler(trident.pid());
    r.start = pointNow(trident);
    std::cerr << "soak: trident pid " << trident.pid() << ", OpenIGTLink port " << *port << ", " << o.rate_hz
              << " Hz for " << o.duration_s << " s (warm-up " << *o.warmup_s << " s); work folder " << o.work.string()
              << "\n";

    const auto at = [&](double s) {
        return trident.started() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
    };
    // The mix until `until_s` (since trident started) or until trident ends; a progress line a minute.
    auto runMix = [&](double until_s) {
        Mix mix(*port, r.mix);
        mix.start();
        auto next_progress = Clock::now() + 60s;
        while (Clock::now() < at(until_s) && !trident.ended()) {
            std::this_thread::sleep_for(std::min<Clock::duration>(200ms, at(until_s) - Clock::now()));
            if (Clock::now() < next_progress) continue;
            next_progress += 60s;
            const auto st = trident.status();
            std::cerr << "soak: t=" << static_cast<long>(secondsSince(trident.started())) << " s, " << st.frames
                      << " frames, VmRSS " << rssKb(trident.pid()) << " kB, " << fdCounts(trident.pid()).at("total")
                      << " fds; " << st.server_line << "\n";
        }
        mix.stop();
    };
    runMix(*o.warmup_s);
    r.server_after_warmup = serverFigures(trident.status().server_line);
    r.warm = settledPoint(trident, r.start.fds.at("total"));
    runMix(o.duration_s - kTailS);
    r.server_end_line = trident.status().server_line;
    r.end = settledPoint(trident, r.start.fds.at("total"));
    r.samples = sampler.samples();
    std::ofstream csv(o.work / "rss.csv");
    csv << "t_s,vmrss_kb\n";
    for (const auto& [t, kb] : r.samples) csv << t << "," << kb << "\n";

    r.exit_code = trident.wait(120s);
    r.session_end = trident.sessionEnd();
    r.status = trident.status();
    r.recording = readRecording(r.recording_file);
    return r;
}

// The targets of the header, in order: one line for each one missed.
std::vector<std::string> missedTargets(const Options& o, const Results& r) {
    std::vector<std::string> missed;
    const std::string log = " (see " + r.stderr_file.string() + ")";
    if (!r.session_end) missed.push_back("trident did not log the end of its session" + log);
    if (r.exit_code != 0) missed.push_back("trident exited with " + std::to_string(r.exit_code) + log);
    if (r.rateHz() < o.min_rate_fraction * o.rate_hz) {
        std::ostringstream m;
        m << "rate: " << r.rateHz() << " Hz is below " << 100 * o.min_rate_fraction << " % of " << o.rate_hz << " Hz";
        missed.push_back(m.str());
    }
    if (o.max_rss_growth_percent) {
        if (r.warm.rss_kb <= 0 || r.end.rss_kb <= 0) {
            missed.push_back("memory: VmRSS could not be read");
        } else if (r.growthPercent() > *o.max_rss_growth_percent) {
            std::ostringstream m;
            m << "memory: VmRSS grew " << r.growthPercent() << " % after warm-up (" << r.warm.rss_kb << " -> "
              << r.end.rss_kb << " kB, " << r.growthBytesPerFrame(o.rate_hz) << " bytes a frame), more than "
              << *o.max_rss_growth_percent << " %";
            missed.push_back(m.str());
        }
    }
    const long fds_warm = r.warm.fds.at("total"), fds_end = r.end.fds.at("total");
    if (fds_warm < 0 || fds_end < 0) {
        missed.push_back("descriptors: /proc/PID/fd could not be read");
    } else if (fds_end > fds_warm) {
        missed.push_back("descriptors: " + std::to_string(fds_end) + " open at the end, " + std::to_string(fds_warm) +
                         " after warm-up (" + fdsJson(r.warm.fds).dump() + " -> " + fdsJson(r.end.fds).dump() + ")");
    }
    for (const auto& c : r.mix.readers) {
        const std::string who = "reading client " + c.name + ": ";
        if (c.dropped() > 0) {
            missed.push_back(who + std::to_string(c.dropped()) + " of " + std::to_string(c.frames_expected) +
                             " frames dropped");
        }
        if (c.transforms_missing > 0) {
            missed.push_back(who + std::to_string(c.transforms_missing) + " TRANSFORMs missing");
        }
        if (c.out_of_order > 0) missed.push_back(who + std::to_string(c.out_of_order) + " frames out of order");
        if (c.empty_sessions > 0) {
            missed.push_back(who + std::to_string(c.empty_sessions) + " of " + std::to_string(c.sessions) +
                             " sessions received no frame");
        }
        for (const auto& e : c.errors) missed.push_back(who + e);
    }
    if (!r.recording.readable) {
        missed.push_back("recording: " + r.recording_file.string() + " is not readable: " + r.recording.error);
    } else {
        if (r.recording.frames != r.frames()) {
            missed.push_back("recording: " + std::to_string(r.recording.frames) + " frames in the file, " +
                             std::to_string(r.frames()) + " processed (recorder: " + r.status.recorder_line + ")");
        }
        if (!r.recording.numbers_consecutive) {
            missed.push_back("recording: FrameNumbers do not follow each other: " + r.recording.error);
        }
    }
    return missed;
}

json figuresJson(const Options& o, const Results& r, const std::vector<std::string>& missed) {
    long rss_max = 0;
    for (const auto& [t, kb] : r.samples) rss_max = std::max(rss_max, kb);
    json readers = json::array();
    for (const auto& c : r.mix.readers) readers.push_back(readerJson(c));
    json out;
    out["duration_s"] = r.durationS();
    out["rate_hz"] = r.rateHz();
    out["nominal_rate_hz"] = o.rate_hz;
    out["min_rate_hz_1s"] = r.status.min_rate_hz;
    out["frames"] = r.frames();
    out["warmup_s"] = *o.warmup_s;
    out["rss_kb"] = {{"start", r.start.rss_kb},
                     {"warmup", r.warm.rss_kb},
                     {"end", r.end.rss_kb},
                     {"max", rss_max},
                     {"growth_percent", r.growthPercent()},
                     {"slope_kb_per_min", slopeKbPerMin(r.samples, r.warm.t_s)},
                     {"growth_bytes_per_frame", r.growthBytesPerFrame(o.rate_hz)},
                     {"anon_warmup", r.warm.anon_kb},
                     {"anon_end", r.end.anon_kb},
                     {"checked", o.max_rss_growth_percent.has_value()}};
    out["fds"] = {{"start", r.start.fds.at("total")},
                  {"warmup", r.warm.fds.at("total")},
                  {"end", r.end.fds.at("total")},
                  {"warmup_by_kind", fdsJson(r.warm.fds)},
                  {"end_by_kind", fdsJson(r.end.fds)}};
    out["clients"] = {{"reading", readers},
                      {"stalled", r.mix.stalled},
                      {"garbage", r.mix.garbage},
                      {"garbage_bytes", r.mix.garbage_bytes},
                      {"churn_connections", r.mix.churn},
                      {"connect_failures", r.mix.connect_failures}};
    out["server"] = {{"after_warmup", r.server_after_warmup},
                     {"end", serverFigures(r.server_end_line)},
                     {"status_line", r.server_end_line}};
    out["recording"] = {{"frames", r.recording.frames},
                        {"readable", r.recording.readable},
                        {"frame_numbers_consecutive", r.recording.numbers_consecutive},
                        {"status_line", r.status.recorder_line}};
    if (!r.recording.error.empty()) out["recording"]["error"] = r.recording.error;
    out["trident_exit_code"] = r.exit_code;
    out["passed"] = missed.empty();
    out["missed"] = missed;
    return out;
}

void printSummary(const Results& r) {
    std::cerr << "soak: " << r.frames() << " frames in " << r.durationS() << " s (" << r.rateHz() << " Hz); VmRSS "
              << r.warm.rss_kb << " -> " << r.end.rss_kb << " kB (" << r.growthPercent() << " %); fds "
              << r.warm.fds.at("total") << " -> " << r.end.fds.at("total") << "; reading clients dropped";
    for (const auto& c : r.mix.readers) std::cerr << " " << c.dropped() << "/" << c.frames_expected;
    std::cerr << "; " << r.mix.stalled << " stalled, " << r.mix.garbage << " garbage, " << r.mix.churn
              << " churn connections; recording " << r.recording.frames << " frames\n";
}

// Runs the soak; prints the figures; the exit status.
int soak(Options o) {
    const bool own_work = o.work.empty();
    if (own_work) o.work = makeWorkFolder();
    fs::create_directories(o.work / "logs");
    const auto results = runSoak(o);
    if (!results) return kExitSetup;
    const auto missed = missedTargets(o, *results);
    std::cout << figuresJson(o, *results, missed).dump() << std::endl;
    printSummary(*results);
    for (const auto& m : missed) std::cerr << "soak: MISSED " << m << "\n";
    if (!missed.empty()) {
        std::cerr << "soak: the work folder is kept: " << o.work.string() << "\n";
        return kExitMissed;
    }
    if (own_work && !o.keep) {
        std::error_code ec;
        fs::remove_all(o.work, ec);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::optional<Options> options;
    try {
        options = parseOptions(argc, argv);
    } catch (const std::exception& e) {
        std::cerr << "soak_driver: " << e.what() << "\n";
        return kExitUsage;
    }
    if (!options) {
        std::cout << "soak_driver [--duration S] [--warmup S] [--rate HZ] [--trident BIN] [--site-template SITE] "
                     "[--work DIR] [--keep] [--max-rss-growth PCT|off]\n";
        return 0;
    }
    try {
        return soak(*options);
    } catch (const std::exception& e) {
        std::cerr << "soak_driver: " << e.what() << "\n";
        return kExitSetup;
    }
}
