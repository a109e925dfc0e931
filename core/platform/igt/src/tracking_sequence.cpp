// Tracking frames <-> PLUS sequence frames; tool poses from a recording.
#include "trident/igt/tracking_sequence.hpp"

#include <sstream>

#include "trident/sdk/errors.hpp"

namespace trident::igt {

namespace {

const ToolPose* findTool(const TrackingFrame& frame, const std::string& name) {
    for (const auto& t : frame.tools)
        if (t.name == name) return &t;
    return nullptr;
}

ToolStatus statusOf(const SequenceTransform& t) {
    if (t.tool_status) return *t.tool_status;
    switch (t.status) {
        case PlusStatus::OK: return ToolStatus::OK;
        case PlusStatus::MISSING: return ToolStatus::MISSING;
        case PlusStatus::INVALID: return ToolStatus::BAD_FIT;
    }
    return ToolStatus::BAD_FIT;
}

std::string statusName(const SequenceTransform& t) {
    return t.tool_status ? std::string(toString(*t.tool_status)) : std::string(toString(t.status));
}

}  // namespace

std::string transformName(const std::string& tool, const std::string& reference) { return tool + "To" + reference; }

std::vector<RelativePose> relativePoses(const TrackingFrame& frame, const std::string& reference_tool,
                                        const std::string& tracker_name) {
    std::vector<RelativePose> out;
    const ToolPose* ref = reference_tool.empty() ? nullptr : findTool(frame, reference_tool);
    for (const auto& t : frame.tools) {
        RelativePose r;
        r.tool = t.name;
        r.fre_mm = t.fre_mm;
        if (reference_tool.empty() || t.name == reference_tool) {
            r.name = transformName(t.name, tracker_name);
            r.status = t.status;
            if (t.pose) r.pose = t.pose->matrix();
        } else {
            r.name = transformName(t.name, reference_tool);
            const ToolStatus ref_status = ref ? ref->status : ToolStatus::MISSING;
            r.status = !isUsable(t.status) ? t.status : (!isUsable(ref_status) ? ref_status : t.status);
            if (t.pose && ref && ref->pose) r.pose = ref->pose->matrix().inverse(Eigen::Isometry) * t.pose->matrix();
        }
        out.push_back(std::move(r));
    }
    return out;
}

SequenceFrame toSequenceFrame(const TrackingFrame& frame, double timestamp_s, const RecordOptions& options) {
    SequenceFrame f;
    f.frame_number = frame.timestamp.frame_index;
    f.timestamp_s = timestamp_s;
    f.cameras = frame.cameras;
    const auto add = [&f](const RelativePose& r) {
        SequenceTransform t;
        t.status = plusStatusOf(r.status);
        t.tool_status = r.status;
        t.has_pose = r.pose.has_value();
        if (r.pose) t.matrix = *r.pose;
        t.fre_mm = r.fre_mm;
        f.transforms[r.name] = t;
    };
    for (const auto& r : relativePoses(frame, "", options.tracker_name)) add(r);
    if (!options.reference_tool.empty()) {
        for (const auto& r : relativePoses(frame, options.reference_tool, options.tracker_name)) {
            if (r.tool != options.reference_tool) add(r);
        }
    }
    return f;
}

TrackingFrame toTrackingFrame(const SequenceFrame& frame, const std::vector<ReplayTool>& tools) {
    TrackingFrame out;
    out.cameras = frame.cameras;
    for (const auto& rt : tools) {
        ToolPose p;
        p.name = rt.tool;
        const auto it = frame.transforms.find(rt.transform);
        if (it == frame.transforms.end()) {
            p.status = ToolStatus::MISSING;
        } else {
            p.status = statusOf(it->second);
            if (it->second.has_pose) p.pose = RigidTransform(rt.tool, frames::kTracker, it->second.matrix);
            p.fre_mm = it->second.fre_mm;
        }
        out.tools.push_back(std::move(p));
    }
    return out;
}

std::string ToolPoseRecording::summary() const {
    std::ostringstream o;
    o << samples.size() << " of " << frames << " frames used (" << transform_name << ")";
    if (skipped > 0) {
        o << "; " << skipped << " skipped:";
        bool first = true;
        for (const auto& [s, n] : skipped_by_status) {
            o << (first ? " " : ", ") << s << " " << n;
            first = false;
        }
    }
    return o.str();
}

ToolPoseRecording readToolPoses(const std::filesystem::path& file, const std::string& tool,
                                const ToolPoseOptions& options) {
    const Sequence seq = readSequence(file);
    const auto names = seq.transformNames();
    const auto has = [&names](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    const auto list = [&names] {
        std::string s;
        for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
        return s.empty() ? std::string("none") : s;
    };
    std::string direct;
    std::string tool_to_tracker, ref_to_tracker;
    if (has(tool)) {
        direct = tool;
    } else if (has(transformName(tool, options.reference))) {
        direct = transformName(tool, options.reference);
    } else if (options.reference != kTrackerName && has(transformName(tool, kTrackerName)) &&
               has(transformName(options.reference, kTrackerName))) {
        tool_to_tracker = transformName(tool, kTrackerName);
        ref_to_tracker = transformName(options.reference, kTrackerName);
    } else {
        throw ConfigError(file.string(), "no transform " + transformName(tool, options.reference) +
                                             " for tool '" + tool + "'; the file has: " + list());
    }
    ToolPoseRecording rec;
    rec.file = file;
    rec.transform_name = direct.empty() ? tool_to_tracker + " + " + ref_to_tracker : direct;
    rec.frames = seq.frames.size();
    const std::string fname = file.string();
    for (const auto& f : seq.frames) {
        const SequenceTransform* t = nullptr;
        const SequenceTransform* r = nullptr;
        std::string bad;
        if (!direct.empty()) {
            const auto it = f.transforms.find(direct);
            if (it == f.transforms.end()) bad = "MISSING";
            else t = &it->second;
        } else {
            const auto it = f.transforms.find(tool_to_tracker);
            const auto jt = f.transforms.find(ref_to_tracker);
            if (it == f.transforms.end() || jt == f.transforms.end()) bad = "MISSING";
            else {
                t = &it->second;
                r = &jt->second;
            }
        }
        const auto okay = [&options](const SequenceTransform& x) {
            if (x.status != PlusStatus::OK || !x.has_pose) return false;
            if (options.strict_ok && x.tool_status && *x.tool_status != ToolStatus::OK) return false;
            return true;
        };
        if (bad.empty() && t && !okay(*t)) bad = statusName(*t);
        if (bad.empty() && r && !okay(*r)) bad = "reference " + statusName(*r);
        if (!bad.empty()) {
            ++rec.skipped;
            ++rec.skipped_by_status[bad];
            continue;
        }
        Eigen::Isometry3d pose = t->matrix;
        if (r) pose = r->matrix.inverse(Eigen::Isometry) * t->matrix;
        for (const SequenceTransform* x : {t, r}) {
            if (!x) continue;
            const Eigen::Matrix3d R = x->matrix.linear();
            const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
            if (err > options.max_orthonormality_error || R.determinant() < 0) {
                std::ostringstream m;
                m << "the rotation block is not a rotation (max |R^T R - I| = " << err << ", det = " << R.determinant()
                  << "; tolerance " << options.max_orthonormality_error << ")";
                throw ConfigError(fname + ":" + std::to_string(x->line), m.str());
            }
        }
        rec.samples.push_back({pose, fname + ":" + std::to_string(t->line)});
        rec.timestamps_s.push_back(f.timestamp_s);
        rec.statuses.push_back(t->tool_status.value_or(ToolStatus::OK));
    }
    if (rec.samples.empty()) {
        throw ConfigError(fname, "no frame of " + rec.transform_name + " has the status OK (" + rec.summary() + ")");
    }
    return rec;
}

TouchDetection detectTouches(const ToolPoseRecording& recording, const Eigen::Vector3d& tip_mm,
                             const TouchOptions& options) {
    std::vector<Eigen::Vector3d> tips;
    std::vector<std::string> sources;
    tips.reserve(recording.samples.size());
    sources.reserve(recording.samples.size());
    for (const auto& s : recording.samples) {
        tips.push_back(s.pose * tip_mm);
        sources.push_back(s.source);
    }
    return detectTouches(recording.timestamps_s, tips, sources, options);
}

}  // namespace trident::igt
