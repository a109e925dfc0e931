// VirtualDisplay: the current DISPLAY, or a private Xvfb (-displayfd) for the object's lifetime.
#include "trident/virtual_display/virtual_display.hpp"

#include <X11/Xlib.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace trident::virtual_display {
namespace {

std::string lastLines(const std::string& file, std::size_t max_chars = 600) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    if (text.size() > max_chars) text = "..." + text.substr(text.size() - max_chars);
    return text.empty() ? std::string() : "; its output: " + text;
}

std::string exitText(int status) {
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
    return "stopped";
}

class FileDescriptor {
public:
    explicit FileDescriptor(int fd = -1) : fd_(fd) {}
    ~FileDescriptor() { reset(); }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }
    void reset() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }

private:
    int fd_;
};

}  // namespace

bool displayUsable(const std::string& name) {
    const char* env = std::getenv("DISPLAY");
    const std::string display = name.empty() ? (env ? env : "") : name;
    if (display.empty()) return false;
    Display* d = XOpenDisplay(display.c_str());
    if (!d) return false;
    XCloseDisplay(d);
    return true;
}

bool displayHasGlx(const std::string& name) {
    Display* d = XOpenDisplay(name.c_str());
    if (!d) return false;
    int opcode = 0, event = 0, error = 0;
    const bool glx = XQueryExtension(d, "GLX", &opcode, &event, &error) != 0;
    XCloseDisplay(d);
    return glx;
}

std::optional<std::string> findProgram(const std::string& program) {
    if (program.empty()) return std::nullopt;
    if (program.find('/') != std::string::npos) {
        if (::access(program.c_str(), X_OK) == 0 && !std::filesystem::is_directory(program)) return program;
        return std::nullopt;
    }
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    for (std::string dir; std::getline(dirs, dir, ':');) {
        const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
        if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    }
    return std::nullopt;
}

VirtualDisplay::VirtualDisplay(const VirtualDisplayOptions& options) {
    if (!options.force) {
        const char* env = std::getenv("DISPLAY");
        if (env && *env && displayUsable(env)) {
            name_ = env;
            return;
        }
    }
    start(options);
}

VirtualDisplay::~VirtualDisplay() { stop(); }

std::string VirtualDisplay::describe() const {
    if (started()) return "private Xvfb " + name_ + " (pid " + std::to_string(pid_) + ")";
    return "DISPLAY " + name_;
}

void VirtualDisplay::start(const VirtualDisplayOptions& options) {
    const auto program = findProgram(options.program);
    if (!program) {
        throw VirtualDisplayError("no usable X display (DISPLAY " +
                                  std::string(std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "unset") +
                                  ") and " + options.program +
                                  " is not found on PATH; install the xvfb package (scripts/bootstrap.sh)");
    }
    auto log_template = (std::filesystem::temp_directory_path() / "trident-xvfb-XXXXXX").string();
    std::vector<char> log_name(log_template.begin(), log_template.end());
    log_name.push_back('\0');
    FileDescriptor log(::mkostemp(log_name.data(), O_CLOEXEC));
    if (log.get() < 0) throw VirtualDisplayError("cannot create Xvfb's log file in " + log_template);
    log_file_ = log_name.data();

    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
        const std::string what = std::strerror(errno);
        stop();
        throw VirtualDisplayError("pipe: " + what);
    }
    FileDescriptor read_end(fds[0]), write_end(fds[1]);

    // Everything the child needs is prepared before fork (only async-signal-safe calls after it).
    const std::string fd_text = std::to_string(write_end.get());
    std::vector<std::string> args = {*program, "-displayfd", fd_text, "-screen", "0", options.screen,
                                     "-nolisten", "tcp", "-noreset"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);

    const pid_t pid = ::fork();
    if (pid < 0) {
        const std::string what = std::strerror(errno);
        if (null_fd >= 0) ::close(null_fd);
        stop();
        throw VirtualDisplayError("fork: " + what);
    }
    if (pid == 0) {
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (::getppid() != parent) ::_exit(126);
        ::setpgid(0, 0);  // not in the caller's terminal job: a Ctrl-C reaches us, and we stop it
        if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
        ::dup2(log.get(), STDOUT_FILENO);
        ::dup2(log.get(), STDERR_FILENO);
        ::fcntl(write_end.get(), F_SETFD, 0);  // inherited across exec
        ::execv(argv[0], argv.data());
        const char msg[] = "exec of Xvfb failed\n";
        [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
        ::_exit(127);
    }
    if (null_fd >= 0) ::close(null_fd);
    pid_ = pid;
    write_end.reset();  // EOF on read_end once Xvfb closes or exits

    const auto fail = [&](const std::string& what) {
        const std::string detail = lastLines(log_file_);
        stop();
        throw VirtualDisplayError(*program + " " + what + detail);
    };
    const auto deadline = std::chrono::steady_clock::now() + options.timeout;
    std::string number;
    while (number.find('\n') == std::string::npos) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            fail("did not report a display within " + std::to_string(options.timeout.count()) + " ms");
        }
        pollfd p{read_end.get(), POLLIN, 0};
        const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 100)));
        if (r < 0 && errno != EINTR) fail(std::string("poll: ") + std::strerror(errno));
        if (r > 0) {
            char buf[32];
            const ssize_t n = ::read(read_end.get(), buf, sizeof buf);
            if (n > 0) {
                number.append(buf, static_cast<std::size_t>(n));
                continue;
            }
            if (n == 0) {  // Xvfb closed the pipe without a display number: it has exited or will
                int status = 0;
                if (::waitpid(pid_, &status, 0) == pid_) {
                    pid_ = -1;
                    fail(exitText(status) + " before reporting a display");
                }
                fail("closed its -displayfd pipe without reporting a display");
            }
            if (errno != EINTR && errno != EAGAIN) fail(std::string("read: ") + std::strerror(errno));
        }
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            fail(exitText(status) + " before reporting a display");
        }
    }
    number.erase(number.find('\n'));
    if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos)
        fail("reported an unexpected display \"" + number + "\"");
    name_ = ":" + number;
    if (!displayUsable(name_)) fail("reported display " + name_ + ", but it does not accept connections");
}

void VirtualDisplay::stop() noexcept {
    if (pid_ > 0) {
        ::kill(pid_, SIGTERM);
        int status = 0;
        bool reaped = false;
        for (int i = 0; i < 300 && !reaped; ++i) {  // up to 3 s for a clean exit
            const pid_t r = ::waitpid(pid_, &status, WNOHANG);
            reaped = r == pid_ || (r < 0 && errno == ECHILD);
            if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        if (!reaped) {
            ::kill(pid_, SIGKILL);
            while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
            }
        }
        pid_ = -1;
    }
    if (!log_file_.empty()) {
        std::error_code ec;
        std::filesystem::remove(log_file_, ec);
        log_file_.clear();
    }
}

}  // namespace trident::virtual_display
