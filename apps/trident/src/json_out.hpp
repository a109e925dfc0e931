#pragma once
// JSON forms of tracking results shared by the commands.
#include <cctype>
#include <nlohmann/json.hpp>
#include <string>

#include "trident/sdk/tracker.hpp"
#include "trident/tracking/pipeline.hpp"

namespace trident::cli {

inline std::string lower(std::string_view s) {
    std::string out(s);
    for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

inline nlohmann::json poseJson(const RigidTransform& t) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) a.push_back(t.matrix().matrix()(r, c));
    }
    return a;
}

// One line of `trident track --json` (BRIEF section 4).
inline nlohmann::json frameJson(const tracking::PipelineFrame& f) {
    nlohmann::json j{{"frame", f.frame.timestamp.frame_index}};
    j["cameras"] = nlohmann::json::object();
    j["detections"] = nlohmann::json::object();
    for (const auto& [name, report] : f.cameras) {
        j["cameras"][name] = lower(toString(report.status));
        auto& d = j["detections"][name] = nlohmann::json::array();
        for (const auto& p : report.detections) d.push_back({p.x(), p.y()});
    }
    j["points"] = nlohmann::json::array();
    for (const auto& p : f.points) j["points"].push_back({p.x(), p.y(), p.z()});
    j["tools"] = nlohmann::json::array();
    for (const auto& t : f.frame.tools) {
        nlohmann::json tj{{"name", t.name}, {"status", std::string(toString(t.status))}, {"cameras_used", t.cameras_used}};
        tj["pose"] = t.pose ? poseJson(*t.pose) : nlohmann::json(nullptr);
        tj["fre_mm"] = t.fre_mm ? nlohmann::json(*t.fre_mm) : nlohmann::json(nullptr);
        j["tools"].push_back(tj);
    }
    if (!f.messages.empty()) j["messages"] = f.messages;
    return j;
}

}  // namespace trident::cli
