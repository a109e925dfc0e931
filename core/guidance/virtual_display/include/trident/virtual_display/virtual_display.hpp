#pragma once
// An X display to render on: the current DISPLAY when an X server answers there, otherwise (or when
// forced) a private Xvfb started for the lifetime of the object. Debian's VTK 9.1 renders through GLX
// only, so even off-screen rendering needs an X server; this lets a headless machine render too.
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>

#include "trident/sdk/errors.hpp"

namespace trident::virtual_display {

// Xvfb is missing, failed to start, did not become ready in time, or its display does not answer.
class VirtualDisplayError : public Error {
public:
    using Error::Error;
};

struct VirtualDisplayOptions {
    std::string program = "Xvfb";  // searched on PATH unless it contains a '/'
    std::string screen = "1920x1080x24";
    std::chrono::milliseconds timeout{15000};  // until Xvfb reports its display number
    bool force = false;                        // start Xvfb even when DISPLAY is usable
};

// RAII: the constructor picks or starts the display (throws VirtualDisplayError), the destructor stops
// and reaps the Xvfb it started (SIGTERM, then SIGKILL after a grace period). Xvfb picks a free display
// number itself (-displayfd) and dies with the thread that created the object (PR_SET_PDEATHSIG), so a
// crash leaves no server behind. The process environment (DISPLAY) is not changed.
class VirtualDisplay {
public:
    explicit VirtualDisplay(const VirtualDisplayOptions& options = {});
    ~VirtualDisplay();
    VirtualDisplay(const VirtualDisplay&) = delete;
    VirtualDisplay& operator=(const VirtualDisplay&) = delete;

    const std::string& name() const { return name_; }  // e.g. ":0" or ":3"
    bool started() const { return pid_ > 0; }           // true when this object runs an Xvfb
    pid_t pid() const { return pid_; }                  // the Xvfb's pid, -1 when the existing display is used
    std::string describe() const;                       // e.g. "private Xvfb :3 (pid 1234)" or "DISPLAY :0"

private:
    void start(const VirtualDisplayOptions& options);
    void stop() noexcept;

    std::string name_;
    pid_t pid_ = -1;
    std::string log_file_;  // Xvfb's stderr, quoted in errors
};

// Whether an X server answers at `name` (empty: $DISPLAY; false when that is unset).
bool displayUsable(const std::string& name = "");
// Whether the server at `name` offers GLX (needed by VTK's OpenGL render windows).
bool displayHasGlx(const std::string& name);
// `program` resolved on PATH (or checked as given when it contains a '/'); nullopt when not executable.
std::optional<std::string> findProgram(const std::string& program);

}  // namespace trident::virtual_display
