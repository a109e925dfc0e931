#include "trident/genicam/statistics.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

namespace trident::genicam {
namespace {

double round3(double v) { return static_cast<double>(static_cast<long long>(v * 1000.0 + (v >= 0 ? 0.5 : -0.5))) / 1000.0; }

}  // namespace

std::string toJson(const RigStatistics& s) {
    nlohmann::json j;
    j["uptime_s"] = round3(s.uptime_s);
    j["sets"] = {{"delivered", s.sets_delivered},
                 {"complete", s.sets_complete},
                 {"incomplete", s.sets_incomplete},
                 {"dropped", s.sets_dropped},
                 {"overflowed", s.sets_overflowed}};
    j["cameras"] = nlohmann::json::array();
    for (const auto& c : s.cameras) {
        j["cameras"].push_back({{"name", c.name},
                                {"device", c.device},
                                {"state", c.state},
                                {"frames",
                                 {{"received", c.frames_received},
                                  {"delivered", c.frames_delivered},
                                  {"dropped", c.frames_dropped},
                                  {"missed", c.frames_missed},
                                  {"discarded", c.frames_discarded}}},
                                {"id_resyncs", c.id_resyncs},
                                {"connects", c.connects},
                                {"reconnects", c.reconnects},
                                {"connect_failures", c.connect_failures},
                                {"latency_ms", {{"mean", round3(c.latency_ms_mean)}, {"max", round3(c.latency_ms_max)}}},
                                {"skew_ms", {{"mean", round3(c.skew_ms_mean)}, {"max", round3(c.skew_ms_max)}}},
                                {"last_outage_s", round3(c.last_outage_s)},
                                {"last_error", c.last_error}});
    }
    return j.dump();
}

std::string summaryLine(const RigStatistics& s) {
    std::string out = "sets " + std::to_string(s.sets_delivered) + " (" + std::to_string(s.sets_incomplete) +
                      " incomplete, " + std::to_string(s.sets_dropped) + " dropped)";
    char buf[256];
    for (const auto& c : s.cameras) {
        std::snprintf(buf, sizeof buf, " | %s %s %llu fr, %llu drop, %llu miss, lat %.1f/%.1f ms, skew %.2f ms, %llu reconn",
                      c.name.c_str(), c.state.c_str(), static_cast<unsigned long long>(c.frames_delivered),
                      static_cast<unsigned long long>(c.frames_dropped), static_cast<unsigned long long>(c.frames_missed),
                      c.latency_ms_mean, c.latency_ms_max, c.skew_ms_mean, static_cast<unsigned long long>(c.reconnects));
        out += buf;
    }
    return out;
}

}  // namespace trident::genicam
