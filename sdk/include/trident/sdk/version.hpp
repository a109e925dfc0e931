#pragma once
// Trident SDK version and plugin ABI version.
#include <cstdint>

namespace trident {

inline constexpr const char* kSdkVersion = "0.2.0";

// Bumped whenever an SDK interface or type crossing the plugin boundary changes layout.
inline constexpr std::uint32_t kPluginAbiVersion = 2;  // 2: tracking sinks

}  // namespace trident
