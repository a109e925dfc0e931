#include "trident/navigation/session_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "trident/instrument_calibration/instrument_file.hpp"

namespace trident::navigation {

namespace {

using config::Json;

Json matrixToJson(const Eigen::Isometry3d& m) {
    Json a = Json::array();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a.push_back(m.matrix()(r, c));
    return a;
}

Eigen::Isometry3d matrixFromJson(const Json& a, const std::string& where) {
    if (!a.is_array() || a.size() != 16) throw ConfigError(where, "expected 16 numbers (row-major 4x4)");
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) {
        if (!a[static_cast<std::size_t>(i)].is_number()) throw ConfigError(where, "expected 16 numbers");
        m(i / 4, i % 4) = a[static_cast<std::size_t>(i)].get<double>();
    }
    Eigen::Isometry3d iso;
    iso.matrix() = m;
    return iso;
}

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Eigen::Vector3d vecFrom(const Json& a, const std::string& where) {
    if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
        throw ConfigError(where, "expected [x, y, z]");
    return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}

}  // namespace

Json toJson(const NavigationFrame& frame) {
    Json j{{"state", toString(frame.state)}, {"reason", frame.reason}};
    if (frame.guidance) {
        const auto& g = *frame.guidance;
        j["guidance"] = {{"tip_mm", vec(g.tip_mm)},
                         {"axis", vec(g.axis)},
                         {"entry_distance_mm", g.entry_distance_mm},
                         {"lateral_mm", g.lateral_mm},
                         {"angle_deg", g.angle_deg},
                         {"depth_mm", g.depth_mm},
                         {"depth_to_apex_mm", g.depth_to_apex_mm}};
    } else {
        j["guidance"] = nullptr;
    }
    Json alarms = Json::array();
    for (const auto& a : frame.alarms) alarms.push_back(a.name);
    j["alarms"] = alarms;
    return j;
}

SessionLogWriter::SessionLogWriter(const std::filesystem::path& path, const Navigator& navigator, bool fsync)
    : path_(path), fsync_(fsync) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw ConfigError(path.string(), std::string("cannot write the session log: ") + std::strerror(errno));
    const auto& o = navigator.options();
    Json canal = Json::array();
    for (const auto& p : o.nerve_canal_mm) canal.push_back(vec(p));
    writeLine({{"type", "session"},
               {"instrument", instrument_calibration::toJson(navigator.instrument())},
               {"reference_to_image", matrixToJson(navigator.referenceToImage().matrix())},
               {"reference_to_image_frames",
                Json::array({navigator.referenceToImage().from(), navigator.referenceToImage().to()})},
               {"plan", {{"entry_mm", vec(navigator.plan().entry_mm)}, {"apex_mm", vec(navigator.plan().apex_mm)}}},
               {"options",
                {{"instrument_tool", o.instrument_tool},
                 {"reference_tool", o.reference_tool},
                 {"stale_after_ms", o.stale_after_ms},
                 {"apex_warning_mm", o.apex_warning_mm},
                 {"nerve_canal_mm", canal},
                 {"nerve_canal_radius_mm", o.nerve_canal_radius_mm},
                 {"nerve_margin_mm", o.nerve_margin_mm},
                 {"implant_radius_mm", o.implant_radius_mm}}}});
}

SessionLogWriter::~SessionLogWriter() {
    if (fd_ >= 0) ::close(fd_);
}

void SessionLogWriter::writeLine(const Json& j) {
    const std::string line = j.dump() + "\n";
    std::size_t done = 0;
    while (done < line.size()) {
        const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const int error = errno;
            if (done > 0 && ::ftruncate(fd_, written_) != 0) {
                throw DeviceError(path_.string() + ": session log write failed (" + std::strerror(error) +
                                  ") and its incomplete last line could not be removed");
            }
            throw DeviceError(path_.string() + ": session log stopped after " + std::to_string(frames_written_) +
                              " frames" + (last_frame_ ? " (frame index " + std::to_string(*last_frame_) + ")" : "") +
                              ": " + std::strerror(error) + "; the lines before are complete");
        }
        done += static_cast<std::size_t>(n);
    }
    written_ += static_cast<off_t>(line.size());
    if (fsync_) ::fdatasync(fd_);
}

void SessionLogWriter::writeFrame(const TrackingFrame& frame, const NavigationFrame& guidance, double age_ms) {
    if (!have_t0_) {
        t0_ = frame.timestamp.time;
        have_t0_ = true;
    }
    Json cameras = Json::object();
    for (const auto& [name, s] : frame.cameras) cameras[name] = std::string(toString(s));
    Json tools = Json::array();
    for (const auto& t : frame.tools) {
        Json tj{{"name", t.name}, {"status", std::string(toString(t.status))}, {"cameras_used", t.cameras_used},
                {"markers_used", t.markers_used}};
        tj["pose"] = t.pose ? matrixToJson(t.pose->matrix()) : Json(nullptr);
        tj["pose_frames"] = t.pose ? Json::array({t.pose->from(), t.pose->to()}) : Json(nullptr);
        tj["fre_mm"] = t.fre_mm ? Json(*t.fre_mm) : Json(nullptr);
        tools.push_back(std::move(tj));
    }
    Json j{{"type", "frame"},
           {"index", frame.timestamp.frame_index},
           {"t_ms", std::chrono::duration<double, std::milli>(frame.timestamp.time - t0_).count()},
           {"age_ms", age_ms},
           {"cameras", cameras},
           {"tools", tools}};
    j.update(toJson(guidance));
    writeLine(j);
    ++frames_written_;
    last_frame_ = frame.timestamp.frame_index;
}

void SessionLogWriter::writeEvent(const kernel::Event& event) {
    writeLine({{"type", "event"},
               {"event", event.type},
               {"source", event.source},
               {"severity", kernel::toString(event.severity)},
               {"message", event.message},
               {"index", event.timestamp.frame_index}});
}

SessionLog readSessionLog(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(path.string(), "cannot open the session log");
    SessionLog log;
    std::string line;
    int number = 0;
    std::vector<std::string> lines;
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool ends_with_newline = !content.empty() && content.back() == '\n';
    std::size_t start = 0;
    while (start < content.size()) {
        const auto end = content.find('\n', start);
        lines.push_back(content.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) break;
        start = end + 1;
    }
    for (std::size_t i = 0; i < lines.size(); ++i) {
        number = static_cast<int>(i) + 1;
        const std::string where = path.string() + ":" + std::to_string(number);
        const bool last = i + 1 == lines.size();
        Json j;
        try {
            j = Json::parse(lines[i]);
        } catch (const Json::parse_error& e) {
            if (last && !ends_with_newline) {
                ++log.truncated_lines;  // the frame in flight when the writer stopped
                break;
            }
            throw ConfigError(where, std::string("not a JSON line: ") + e.what());
        }
        const auto type_it = j.is_object() ? j.find("type") : j.end();  // a line may be any JSON value
        const std::string type = type_it != j.end() && type_it->is_string() ? type_it->get<std::string>() : "";
        if (i == 0) {
            if (type != "session") throw ConfigError(where, "expected the session header line first");
            log.header = j;
            continue;
        }
        if (type == "event") continue;
        if (type != "frame") throw ConfigError(where, "unknown line type '" + type + "'");
        try {
            LoggedFrame f;
            f.frame.timestamp.frame_index = j.at("index").get<std::uint64_t>();
            f.frame.timestamp.time = SteadyClock::time_point(std::chrono::duration_cast<SteadyClock::duration>(
                std::chrono::duration<double, std::milli>(j.at("t_ms").get<double>())));
            f.age_ms = j.at("age_ms").get<double>();
            for (const auto& [name, s] : j.at("cameras").items()) {
                const auto status = cameraStatusFromString(s.get<std::string>());
                if (!status) throw ConfigError(where + ": /cameras/" + name, "unknown camera status");
                f.frame.cameras[name] = *status;
            }
            for (const auto& tj : j.at("tools")) {
                ToolPose t;
                t.name = tj.at("name").get<std::string>();
                const auto status = toolStatusFromString(tj.at("status").get<std::string>());
                if (!status) throw ConfigError(where + ": /tools/" + t.name, "unknown tool status");
                t.status = *status;
                if (!tj.at("pose").is_null()) {
                    const auto& fr = tj.at("pose_frames");
                    t.pose = RigidTransform(fr.at(0).get<std::string>(), fr.at(1).get<std::string>(),
                                            matrixFromJson(tj.at("pose"), where + ": /tools/" + t.name + "/pose"));
                }
                if (!tj.at("fre_mm").is_null()) t.fre_mm = tj.at("fre_mm").get<double>();
                t.cameras_used = tj.at("cameras_used").get<std::vector<std::string>>();
                t.markers_used = tj.at("markers_used").get<int>();
                f.frame.tools.push_back(std::move(t));
            }
            f.navigation = {{"state", j.at("state")}, {"reason", j.at("reason")}, {"guidance", j.at("guidance")},
                            {"alarms", j.at("alarms")}};
            log.frames.push_back(std::move(f));
        } catch (const Json::exception& e) {
            throw ConfigError(where, std::string("malformed frame line: ") + e.what());
        }
    }
    if (log.header.is_null()) throw ConfigError(path.string(), "empty session log");
    return log;
}

Navigator navigatorFromLog(const SessionLog& log) {
    const auto& h = log.header;
    const std::string where = "session header";
    try {
        const config::JsonReader instrument(h.at("instrument"), where, "/instrument");
        InstrumentModel model = instrument_calibration::readInstrumentModel(instrument);
        // The registration with the frames it was logged with (logs before they were written: reference -> image);
        // the navigator refuses any other.
        std::string from = frames::kReference, to = frames::kImage;
        if (h.contains("reference_to_image_frames")) {
            from = h.at("reference_to_image_frames").at(0).get<std::string>();
            to = h.at("reference_to_image_frames").at(1).get<std::string>();
        }
        const RigidTransform reg(from, to, matrixFromJson(h.at("reference_to_image"), where + ": /reference_to_image"));
        if (from != frames::kReference || to != frames::kImage) {
            throw ConfigError(where + ": /reference_to_image_frames",
                              "expected the registration reference->image, got " + reg.describe());
        }
        PlannedAxis plan{vecFrom(h.at("plan").at("entry_mm"), where + ": /plan/entry_mm"),
                         vecFrom(h.at("plan").at("apex_mm"), where + ": /plan/apex_mm")};
        const auto& o = h.at("options");
        NavigatorOptions options;
        options.instrument_tool = o.at("instrument_tool").get<std::string>();
        options.reference_tool = o.at("reference_tool").get<std::string>();
        options.stale_after_ms = o.at("stale_after_ms").get<double>();
        options.apex_warning_mm = o.at("apex_warning_mm").get<double>();
        for (const auto& p : o.at("nerve_canal_mm")) options.nerve_canal_mm.push_back(vecFrom(p, where));
        options.nerve_canal_radius_mm = o.at("nerve_canal_radius_mm").get<double>();
        options.nerve_margin_mm = o.at("nerve_margin_mm").get<double>();
        options.implant_radius_mm = o.at("implant_radius_mm").get<double>();
        return Navigator(std::move(model), reg, plan, options);
    } catch (const Json::exception& e) {
        throw ConfigError(where, std::string("malformed: ") + e.what());
    }
}

ReplayResult replay(const SessionLog& log) {
    Navigator nav = navigatorFromLog(log);
    ReplayResult r;
    for (const auto& f : log.frames) {
        const auto now = f.frame.timestamp.time + std::chrono::duration_cast<SteadyClock::duration>(
                                                      std::chrono::duration<double, std::milli>(f.age_ms));
        const Json replayed = toJson(nav.update(f.frame, now));
        ++r.frames;
        bool differs = false;
        const auto note = [&](const std::string& what) {
            differs = true;
            if (r.first_differences.size() < 10)
                r.first_differences.push_back("frame " + std::to_string(f.frame.timestamp.frame_index) + ": " + what);
        };
        for (const char* key : {"state", "reason", "alarms"}) {
            if (replayed[key] != f.navigation[key])
                note(std::string(key) + " logged " + f.navigation[key].dump() + ", replayed " + replayed[key].dump());
        }
        const auto& lg = f.navigation["guidance"];
        const auto& rg = replayed["guidance"];
        if (lg.is_null() != rg.is_null()) {
            note("guidance presence differs");
        } else if (!lg.is_null()) {
            for (const auto& [k, v] : lg.items()) {
                const auto& w = rg.at(k);
                const auto cmp = [&](double a, double b) {
                    const double d = std::abs(a - b);
                    r.max_abs_difference = std::max(r.max_abs_difference, d);
                    if (a != b) note(k + " logged " + Json(a).dump() + ", replayed " + Json(b).dump());
                };
                if (v.is_array()) {
                    for (std::size_t i = 0; i < v.size(); ++i) cmp(v[i].get<double>(), w[i].get<double>());
                } else {
                    cmp(v.get<double>(), w.get<double>());
                }
            }
        }
        if (differs) ++r.mismatches;
    }
    return r;
}

}  // namespace trident::navigation
