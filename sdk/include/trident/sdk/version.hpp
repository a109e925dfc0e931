#pragma once
// Trident SDK version and plugin ABI version.
#include <cstdint>

namespace trident {

inline constexpr const char* kSdkVersion = "0.3.0";

// Bumped whenever an SDK interface or type crossing the plugin boundary changes layout.
inline constexpr std::uint32_t kPluginAbiVersion = 3;  // 2: tracking sinks; 3: registration results, evaluators, image trackers

}  // namespace trident
