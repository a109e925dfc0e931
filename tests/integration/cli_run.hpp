#pragma once
// Runs the trident binary and collects its exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace trident::test {

struct Result {
    int code = -1;
    std::string out;
};

// A shell command's exit code and stdout.
inline Result runCommand(const std::string& cmd) {
    Result r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// trident's stdout, with stderr too when `with_stderr`.
inline Result run(const std::string& args, bool with_stderr = true) {
    return runCommand(std::string(TRIDENT_BIN) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

inline Result runStdout(const std::string& args) { return run(args, false); }

}  // namespace trident::test
