#include "trident/instrument_calibration/instrument_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "trident/instrument_calibration/axis.hpp"
#include "trident/instrument_calibration/drill.hpp"
#include "trident/sdk/errors.hpp"

#include "trident/instrument_calibration/refusal.hpp"

namespace trident::instrument_calibration {

using config::jsonVector;

InstrumentModel readInstrumentModel(const config::JsonReader& node) {
    node.expectObject({"name", "tool", "tip_mm", "axis", "drill_model_to_tool", "drill_lengths_mm"});
    InstrumentModel m;
    m.name = node.requiredString("name");
    m.tool = node.requiredString("tool");
    m.tip_mm = node.requiredVector3("tip_mm");
    const Eigen::Vector3d axis = node.requiredVector3("axis");
    if (!(axis.norm() > 1e-9)) node.fail("axis", "expected a non-zero direction, got [0, 0, 0]");
    // A unit axis is kept bit for bit (normalising it again can move its last bit, and a replayed session
    // must reproduce the logged guidance exactly).
    m.axis = std::abs(axis.norm() - 1.0) <= 1e-12 ? axis : Eigen::Vector3d(axis.normalized());

    const auto n = node.requiredNumbers("drill_model_to_tool", 16);
    Eigen::Matrix4d t;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) t(r, c) = n[static_cast<std::size_t>(4 * r + c)];
    const Eigen::RowVector4d last = t.row(3);
    if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
        node.fail("drill_model_to_tool", "expected the last row of a rigid 4x4 transform to be 0 0 0 1, got " +
                                             formatNumber(last(0)) + " " + formatNumber(last(1)) + " " + formatNumber(last(2)) + " " +
                                             formatNumber(last(3)));
    }
    const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
    const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (err > 1e-6) {
        node.fail("drill_model_to_tool", "expected a rigid transform, but the rotation is not orthonormal (max |R^T R - I| = " +
                                             formatNumber(err) + ", at most 1e-06)");
    }
    if (r.determinant() < 0.0) node.fail("drill_model_to_tool", "expected a proper rotation, got a reflection (det R < 0)");
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = r;
    iso.translation() = t.topRightCorner<3, 1>();
    m.drill_model_to_tool = RigidTransform(frames::kDrillModel, m.tool, iso);

    for (const auto& e : node.array("drill_lengths_mm")) {
        const auto& v = e.node();
        if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0.0)) {
            e.failHere("expected a drill length in mm (a finite number > 0), got " + config::describe(v));
        }
        m.drill_lengths_mm.push_back(v.get<double>());
    }
    return m;
}

InstrumentModel loadInstrumentFile(const std::filesystem::path& path) {
    const config::Json j = config::readJsonFile(path);
    return readInstrumentModel(config::JsonReader(j, path.string()));
}

config::Json toJson(const InstrumentModel& model) {
    config::Json j;
    j["name"] = model.name;
    j["tool"] = model.tool;
    j["tip_mm"] = jsonVector(model.tip_mm);
    j["axis"] = jsonVector(model.axis);
    config::Json t = config::Json::array();
    const Eigen::Matrix4d m = model.drill_model_to_tool.matrix().matrix();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) t.push_back(m(r, c));
    j["drill_model_to_tool"] = t;
    j["drill_lengths_mm"] = model.drill_lengths_mm;
    return j;
}

void saveInstrumentFile(const InstrumentModel& model, const std::filesystem::path& path) {
    const config::Json j = toJson(model);
    // Validate what is written, so that a bad model fails here rather than when navigation loads it.
    (void)readInstrumentModel(config::JsonReader(j, path.string()));
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        if (!out) throw ConfigError(path.string(), "cannot be written");
        out << j.dump(2) << "\n";
        if (!out) throw ConfigError(path.string(), "writing failed");
    }
    (void)loadInstrumentFile(path);
}

InstrumentModel makeInstrumentModel(const std::string& name, const std::string& tool, const AxisCalibration& axis,
                                    const DrillCalibration* drill, std::optional<double> mounted_drill_length_mm) {
    InstrumentModel m;
    m.name = name;
    m.tool = tool;
    m.axis = axis.axis;
    m.tip_mm = mounted_drill_length_mm ? replacementDrillTip(axis, *mounted_drill_length_mm) : axis.long_tip_mm;
    m.drill_model_to_tool =
        RigidTransform(frames::kDrillModel, tool, drill ? drill->drill_model_to_tool : Eigen::Isometry3d::Identity());
    m.drill_lengths_mm = {axis.short_length_mm, axis.long_length_mm};
    return m;
}

}  // namespace trident::instrument_calibration
