// Without libFuzzer (GCC builds): replays a few built-in inputs (empty, one byte, "{}", bytes from a fixed
// generator), then every file named on the command line or found under a folder named there (seed
// corpus, regressions), through LLVMFuzzerTestOneInput once each, in name order. A folder or file that
// is absent (no shared data, no pydicom) is skipped, never a failure: a target without seeds still runs
// its regressions and the built-in inputs. An exception escaping the target fails the run, naming the
// input; a crash or sanitizer report names it through the "replaying" line printed before each file.
#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include "fuzz_support.hpp"

namespace {

std::vector<std::string> builtinInputs() {
    std::vector<std::string> inputs = {"", std::string(1, '\0'), "\n", "{}", "[]", "0", ",,,\n,,,\n", "\xff\xff\xff\xff"};
    std::uint32_t state = 0x9e3779b9u;  // fixed, so every run replays the same bytes
    for (const std::size_t size : {16u, 257u, 4096u}) {
        std::string bytes(size, '\0');
        for (auto& c : bytes) {
            state = state * 1664525u + 1013904223u;
            c = static_cast<char>(state >> 24);
        }
        inputs.push_back(std::move(bytes));
    }
    return inputs;
}

bool replay(const std::string& name, const std::string& bytes) {
    try {
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
        return true;
    } catch (const std::exception& e) {
        std::cerr << "FAILED: " << name << ": uncaught " << typeid(e).name() << ": " << e.what() << "\n";
    } catch (...) {
        std::cerr << "FAILED: " << name << ": uncaught non-standard exception\n";
    }
    return false;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::filesystem::path> files;
    for (int i = 1; i < argc; ++i) {
        const std::filesystem::path arg(argv[i]);
        std::error_code ec;
        if (std::filesystem::is_directory(arg, ec)) {
            for (const auto& e : std::filesystem::recursive_directory_iterator(arg, ec))
                if (e.is_regular_file()) files.push_back(e.path());
        } else if (std::filesystem::is_regular_file(arg, ec)) {
            files.push_back(arg);
        } else {
            std::cerr << "skipped (absent): " << arg.string() << "\n";
        }
    }
    std::sort(files.begin(), files.end());
    int failures = 0;
    const auto builtin = builtinInputs();
    for (std::size_t i = 0; i < builtin.size(); ++i)
        if (!replay("built-in input " + std::to_string(i), builtin[i])) ++failures;
    for (const auto& file : files) {
        std::cerr << "replaying " << file.string() << "\n";
        std::ifstream in(file, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (!replay(file.string(), bytes)) ++failures;
    }
    std::cout << "replayed " << files.size() << " file(s) and " << builtin.size() << " built-in input(s), "
              << failures << " failure(s)\n";
    return failures == 0 ? 0 : 1;
}
