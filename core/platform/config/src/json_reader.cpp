#include "trident/config/json_reader.hpp"

#include <fstream>
#include <sstream>

namespace trident::config {

Json readJsonFile(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ConfigError(path.string(), "file not found");
    if (std::filesystem::is_directory(path, ec))
        throw ConfigError(path.string(), "is a folder, expected a JSON file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(path.string(), "cannot be read");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return parseJson(buffer.str(), path.string());
}

}  // namespace trident::config
