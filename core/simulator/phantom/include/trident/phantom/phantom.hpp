#pragma once
// Synthetic CBCT jaw phantom (paper sections 2.2 and 3): a partly edentulous mandible (tooth 46 missing)
// with cortical and cancellous bone, the right mandibular canal, and a U-type locating tube carrying
// radio-opaque fiducial beads ("developing points") at known positions. Deterministic for a seed; the
// ground truth (bead centres, canal path, the 46 site) is returned with the volume and written beside it.
//
// Frames: the volume is axis-aligned in the patient LPS frame (x to the patient's left, y posterior,
// z superior), in mm; the ridge crest lies at z = 0 and the arch apex (incisors) near (0, 0). The lower
// right quadrant (teeth 41..47) is at x < 0. The tube frame is the frame of the fiducial layout file.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trident/sdk/volume.hpp"

namespace trident::phantom {

// Hounsfield units of the phantom's materials (before noise).
inline constexpr double kAirHu = -1000.0;
inline constexpr double kSoftTissueHu = 40.0;    // canal contents
inline constexpr double kCancellousHu = 400.0;
inline constexpr double kCorticalHu = 1500.0;
inline constexpr double kDentineHu = 1900.0;     // roots
inline constexpr double kEnamelHu = 2400.0;      // crowns
inline constexpr double kTubeHu = 100.0;         // acrylic locating tube and its bead mounts
inline constexpr double kBeadHu = 3000.0;        // radio-opaque beads
inline constexpr double kMinHu = -1024.0;        // voxels are clamped to [kMinHu, kMaxHu]
inline constexpr double kMaxHu = 4000.0;

struct PhantomOptions {
    std::uint64_t seed = 1;   // noise and UIDs; the geometry does not depend on it
    double voxel_mm = 0.2;    // isotropic; 0.5 gives a small fast volume for tests (range 0.1 .. 2)
    double noise_hu = 20.0;   // standard deviation of the additive Gaussian noise (range 0 .. 500)
    // The scanner: a Gaussian point spread of this sigma (0 .. 2 mm; every edge then has partial volume)
    // and scatter, a smooth cupping that lowers the HU towards the centre of the field by up to scatter_hu.
    // 0 and 0: an ideal scanner (crisp material values, which the geometry tests rely on); the experiment
    // uses 0.25 mm and 40 HU (cbct_blur_mm, cbct_scatter_hu).
    double blur_mm = 0.0;
    double scatter_hu = 0.0;
};

struct Tooth {
    int fdi = 0;
    Eigen::Vector3d crown_mm = Eigen::Vector3d::Zero();  // centre of the occlusal end, image frame
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();   // root apex, image frame
    double radius_mm = 0;                                // crown radius
};

struct PhantomTruth {
    std::string series_uid, study_uid, frame_of_reference_uid;
    std::vector<Eigen::Vector3d> fiducials_mm;   // bead centres, image (LPS) frame, in the layout file's order
    double bead_diameter_mm = 0;
    std::vector<Eigen::Vector3d> canal_path_mm;  // right mandibular canal centreline (polyline), image frame
    double canal_radius_mm = 0;
    Eigen::Vector3d site46_crest_mm = Eigen::Vector3d::Zero();  // top of the ridge at the missing 46 (bone surface)
    Eigen::Vector3d site46_axis = -Eigen::Vector3d::UnitZ();    // unit, from the crest into the bone (ideal implant axis)
    double site46_bone_height_mm = 0;            // crest to the top of the canal along that axis
    std::vector<Tooth> teeth;                    // present teeth, FDI order 31..37 then 41..47 (no 46)
    Eigen::Isometry3d tube_to_image = Eigen::Isometry3d::Identity();  // pose of the tube (layout) frame
};

struct Phantom {
    trident::Volume volume;
    PhantomTruth truth;
};

// Builds the phantom volume and its truth. Throws ConfigError("phantom options: <field>") on bad options.
Phantom generateJawPhantom(const PhantomOptions& options = {});

// Writes `volume` as a CT Image Storage series, one uncompressed file per axial slice (CT_0001.dcm, ...),
// into `dir` (created if needed; *.dcm files already there are removed first). UIDs come from `truth`;
// SOP instance UIDs are derived from the series UID, so the files are reproducible byte for byte.
void writeDicomSeries(const trident::Volume& volume, const PhantomTruth& truth, const std::filesystem::path& dir);

// Writes out_dir/dicom/*.dcm and out_dir/truth.json.
void writePhantom(const Phantom& phantom, const std::filesystem::path& out_dir);

nlohmann::json truthToJson(const PhantomTruth& truth);
// `where` names the source (file) in error messages.
PhantomTruth truthFromJson(const nlohmann::json& json, const std::string& where);
void writeTruthFile(const PhantomTruth& truth, const std::filesystem::path& file);
PhantomTruth readTruthFile(const std::filesystem::path& file);

// Bead layout of a locating tube in its own (tube) frame.
struct FiducialLayout {
    std::string name;
    double bead_diameter_mm = 0;
    std::vector<Eigen::Vector3d> beads_mm;
};
// Reads resources/fiducials/u_tube.json-style files: {"name", "bead_diameter_mm", "beads_mm": [[x,y,z], ...]}.
// At least 4 distinct, non-coplanar beads are required.
FiducialLayout loadFiducialLayout(const std::filesystem::path& file);
// The layout the phantom is built with (equal to resources/fiducials/u_tube.json).
FiducialLayout uTubeLayout();

}  // namespace trident::phantom
