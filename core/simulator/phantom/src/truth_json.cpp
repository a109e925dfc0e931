// Ground truth and fiducial layout files.
#include <Eigen/Eigenvalues>
#include <fstream>

#include "trident/config/json_reader.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::phantom {
namespace {

using config::JsonReader;
using Json = nlohmann::json;

constexpr const char* kTruthFormat = "trident-phantom-truth/1";

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json points(const std::vector<Eigen::Vector3d>& p) {
    Json a = Json::array();
    for (const auto& v : p) a.push_back(vec(v));
    return a;
}

std::vector<Eigen::Vector3d> readPoints(const JsonReader& r, std::string_view key) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& e : r.array(key)) out.push_back(e.asVector3());
    return out;
}

Eigen::Vector3d readUnit(const JsonReader& r, std::string_view key) {
    const Eigen::Vector3d v = r.requiredVector3(key);
    if (std::abs(v.norm() - 1.0) > 1e-6) r.fail(key, "expected a unit vector, got length " + std::to_string(v.norm()));
    return v;
}

}  // namespace

Json truthToJson(const PhantomTruth& t) {
    Json j;
    j["format"] = kTruthFormat;
    j["frame"] = "image (LPS), mm";
    j["series_uid"] = t.series_uid;
    j["study_uid"] = t.study_uid;
    j["frame_of_reference_uid"] = t.frame_of_reference_uid;
    j["bead_diameter_mm"] = t.bead_diameter_mm;
    j["fiducials_mm"] = points(t.fiducials_mm);
    j["canal_radius_mm"] = t.canal_radius_mm;
    j["canal_path_mm"] = points(t.canal_path_mm);
    j["site46"] = {{"crest_mm", vec(t.site46_crest_mm)},
                   {"axis", vec(t.site46_axis)},
                   {"bone_height_mm", t.site46_bone_height_mm}};
    j["teeth"] = Json::array();
    for (const auto& tooth : t.teeth) {
        j["teeth"].push_back({{"fdi", tooth.fdi},
                              {"crown_mm", vec(tooth.crown_mm)},
                              {"apex_mm", vec(tooth.apex_mm)},
                              {"radius_mm", tooth.radius_mm}});
    }
    Json rotation = Json::array();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotation.push_back(t.tube_to_image.linear()(r, c));
    j["tube_to_image"] = {{"rotation", rotation}, {"translation_mm", vec(t.tube_to_image.translation())}};
    return j;
}

PhantomTruth truthFromJson(const Json& json, const std::string& where) {
    const JsonReader r(json, where);
    r.expectObject({"format", "frame", "series_uid", "study_uid", "frame_of_reference_uid", "bead_diameter_mm",
                    "fiducials_mm", "canal_radius_mm", "canal_path_mm", "site46", "teeth", "tube_to_image"});
    if (r.requiredString("format") != kTruthFormat) {
        r.fail("format", std::string("expected \"") + kTruthFormat + "\"");
    }
    PhantomTruth t;
    t.series_uid = r.requiredString("series_uid");
    t.study_uid = r.requiredString("study_uid");
    t.frame_of_reference_uid = r.requiredString("frame_of_reference_uid");
    t.bead_diameter_mm = r.requiredNumber("bead_diameter_mm", 0.01, 100.0);
    t.fiducials_mm = readPoints(r, "fiducials_mm");
    t.canal_radius_mm = r.requiredNumber("canal_radius_mm", 0.01, 100.0);
    t.canal_path_mm = readPoints(r, "canal_path_mm");
    if (t.canal_path_mm.size() < 2) r.fail("canal_path_mm", "expected at least 2 points");
    const JsonReader site = r.child("site46");
    site.expectObject({"crest_mm", "axis", "bone_height_mm"});
    t.site46_crest_mm = site.requiredVector3("crest_mm");
    t.site46_axis = readUnit(site, "axis");
    t.site46_bone_height_mm = site.requiredNumber("bone_height_mm", 0.0, 1000.0);
    for (const auto& e : r.array("teeth")) {
        e.expectObject({"fdi", "crown_mm", "apex_mm", "radius_mm"});
        Tooth tooth;
        tooth.fdi = static_cast<int>(e.optionalInteger("fdi", -1, 11, 48));
        if (tooth.fdi < 0) e.fail("fdi", "required FDI tooth number (11 .. 48)");
        tooth.crown_mm = e.requiredVector3("crown_mm");
        tooth.apex_mm = e.requiredVector3("apex_mm");
        tooth.radius_mm = e.requiredNumber("radius_mm", 0.01, 100.0);
        t.teeth.push_back(tooth);
    }
    const JsonReader pose = r.child("tube_to_image");
    pose.expectObject({"rotation", "translation_mm"});
    const std::vector<double> m = pose.requiredNumbers("rotation", 9);
    Eigen::Matrix3d rot;
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) rot(i, c) = m[static_cast<std::size_t>(3 * i + c)];
    if (!(rot.transpose() * rot).isIdentity(1e-6) || rot.determinant() <= 0) {
        pose.fail("rotation", "expected a proper rotation matrix (row-major, 9 numbers)");
    }
    t.tube_to_image = Eigen::Isometry3d::Identity();
    t.tube_to_image.linear() = rot;
    t.tube_to_image.translation() = pose.requiredVector3("translation_mm");
    return t;
}

void writeTruthFile(const PhantomTruth& truth, const std::filesystem::path& file) {
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file);
    out << truthToJson(truth).dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error(file.string() + ": cannot write the phantom truth");
}

PhantomTruth readTruthFile(const std::filesystem::path& file) {
    return truthFromJson(config::readJsonFile(file), file.string());
}

void writePhantom(const Phantom& phantom, const std::filesystem::path& out_dir) {
    writeDicomSeries(phantom.volume, phantom.truth, out_dir / "dicom");
    writeTruthFile(phantom.truth, out_dir / "truth.json");
}

FiducialLayout loadFiducialLayout(const std::filesystem::path& file) {
    const Json json = config::readJsonFile(file);
    const JsonReader r(json, file.string());
    r.expectObject({"name", "bead_diameter_mm", "beads_mm"});
    FiducialLayout layout;
    layout.name = r.requiredString("name");
    if (layout.name.empty()) r.fail("name", "expected a non-empty name");
    layout.bead_diameter_mm = r.requiredNumber("bead_diameter_mm", 0.1, 20.0);
    layout.beads_mm = readPoints(r, "beads_mm");
    const std::size_t n = layout.beads_mm.size();
    if (n < 4) r.fail("beads_mm", "expected at least 4 beads, got " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = i + 1; k < n; ++k) {
            const double d = (layout.beads_mm[i] - layout.beads_mm[k]).norm();
            if (d < layout.bead_diameter_mm) {
                r.fail("beads_mm", "beads " + std::to_string(i) + " and " + std::to_string(k) + " are " +
                                       std::to_string(d) + " mm apart, closer than the bead diameter");
            }
        }
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& b : layout.beads_mm) mean += b;
    mean /= static_cast<double>(n);
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& b : layout.beads_mm) scatter += (b - mean) * (b - mean).transpose();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter / static_cast<double>(n)).eigenvalues();
    if (std::sqrt(std::max(ev.x(), 0.0)) < 0.5) {
        r.fail("beads_mm", "beads are (nearly) coplanar: their spread off the best plane is " +
                               std::to_string(std::sqrt(std::max(ev.x(), 0.0))) + " mm RMS, expected >= 0.5 mm");
    }
    return layout;
}

}  // namespace trident::phantom
