#pragma once
// Shared by the fuzz targets (docs/fuzzing.md): the libFuzzer entry point's declaration, one temporary
// folder per process for readers that take a path (reused by every input, removed at exit), and the
// rule that a reader may refuse an input only with a trident::Error.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "trident/sdk/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace trident::fuzz {

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// <tmp>/trident-fuzz-<pid>: created on first use, removed when the process exits normally.
class TempDir {
public:
    static const std::filesystem::path& path() {
        static const TempDir dir;
        return dir.path_;
    }
    // Empties the folder (for targets that write a folder of files per input).
    static void clear() {
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(path(), ec)) std::filesystem::remove_all(e.path(), ec);
    }

private:
    TempDir() : path_(std::filesystem::temp_directory_path() / ("trident-fuzz-" + std::to_string(::getpid()))) {
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    std::filesystem::path path_;
};

// Writes `bytes` to <temp dir>/<relative> (creating its folder) and returns the path.
inline std::filesystem::path writeFile(const std::filesystem::path& relative, std::string_view bytes) {
    const auto file = TempDir::path() / relative;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return file;
}

// Several files in one input, separated by this line (the seeds are built the same way).
inline constexpr std::string_view kFileSeparator = "\n--trident-fuzz-next-file--\n";
inline std::vector<std::string_view> splitFiles(std::string_view bytes, std::size_t max_files) {
    std::vector<std::string_view> files;
    while (files.size() + 1 < max_files) {
        const auto at = bytes.find(kFileSeparator);
        if (at == std::string_view::npos) break;
        files.push_back(bytes.substr(0, at));
        bytes.remove_prefix(at + kFileSeparator.size());
    }
    files.push_back(bytes);
    return files;
}

// Runs `read`; a trident::Error (ConfigError and the rest) is an expected refusal, anything else
// escapes and is a finding (libFuzzer reports the uncaught exception as a crash).
template <class F>
void refusalsOnly(F&& read) {
    try {
        read();
    } catch (const trident::Error&) {
    }
}

}  // namespace trident::fuzz
