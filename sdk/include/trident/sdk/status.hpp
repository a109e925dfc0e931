#pragma once
// The status vocabulary used everywhere: tools and cameras.
#include <array>
#include <optional>
#include <string_view>

namespace trident {

enum class ToolStatus {
    OK,                 // pose valid from all configured cameras, all markers
    PARTIALLY_VISIBLE,  // a tool with >= 4 markers tracked with one marker hidden
    DEGRADED,           // pose from fewer cameras than configured
    AMBIGUOUS,          // several marker assignments fit; no pose reported as valid
    BAD_FIT,            // FRE over its limit
    OUT_OF_VOLUME,      // outside the calibrated working volume
    MISSING,            // not seen
    STALE,              // the latest pose is too old to be shown as live
};

enum class CameraStatus {
    OK,
    BLOCKED,  // camera delivers frames but sees nothing usable
    MISSING,  // no frame from this camera
    DESYNC,   // frame trigger index or timestamp out of step with the others
};

inline constexpr std::array<ToolStatus, 8> kAllToolStatuses = {
    ToolStatus::OK,      ToolStatus::PARTIALLY_VISIBLE, ToolStatus::DEGRADED, ToolStatus::AMBIGUOUS,
    ToolStatus::BAD_FIT, ToolStatus::OUT_OF_VOLUME,     ToolStatus::MISSING,  ToolStatus::STALE};

inline constexpr std::array<CameraStatus, 4> kAllCameraStatuses = {
    CameraStatus::OK, CameraStatus::BLOCKED, CameraStatus::MISSING, CameraStatus::DESYNC};

constexpr std::string_view toString(ToolStatus s) {
    switch (s) {
        case ToolStatus::OK: return "OK";
        case ToolStatus::PARTIALLY_VISIBLE: return "PARTIALLY_VISIBLE";
        case ToolStatus::DEGRADED: return "DEGRADED";
        case ToolStatus::AMBIGUOUS: return "AMBIGUOUS";
        case ToolStatus::BAD_FIT: return "BAD_FIT";
        case ToolStatus::OUT_OF_VOLUME: return "OUT_OF_VOLUME";
        case ToolStatus::MISSING: return "MISSING";
        case ToolStatus::STALE: return "STALE";
    }
    return "UNKNOWN";
}

constexpr std::string_view toString(CameraStatus s) {
    switch (s) {
        case CameraStatus::OK: return "OK";
        case CameraStatus::BLOCKED: return "BLOCKED";
        case CameraStatus::MISSING: return "MISSING";
        case CameraStatus::DESYNC: return "DESYNC";
    }
    return "UNKNOWN";
}

inline std::optional<ToolStatus> toolStatusFromString(std::string_view s) {
    for (auto v : kAllToolStatuses) {
        if (toString(v) == s) return v;
    }
    return std::nullopt;
}

inline std::optional<CameraStatus> cameraStatusFromString(std::string_view s) {
    for (auto v : kAllCameraStatuses) {
        if (toString(v) == s) return v;
    }
    return std::nullopt;
}

// True where a pose may be used for guidance (possibly with a warning).
constexpr bool isUsable(ToolStatus s) {
    return s == ToolStatus::OK || s == ToolStatus::PARTIALLY_VISIBLE || s == ToolStatus::DEGRADED;
}

}  // namespace trident
