#pragma once
// Post-operative CBCT of the jaw phantom: the same anatomy as generateJawPhantom, drilled and (by
// default) carrying a titanium implant along the actual path, repositioned in the scanner, scanned
// with another voxel size and field of view, its own noise and metal streak artefacts. The truth
// (the post-op -> pre-op transform, the actual entry and apex in both frames) comes with it, so the
// post-operative evaluation (core/patient/postop_evaluation) can be checked against it.
//
// Rendering. The anatomy is the pre-op phantom rendered noise-free on a fine grid
// (PostopOptions::source_voxel_mm), without the locating tube unless asked for (it is taken off
// after surgery: everything above z = 6.8 mm in the pre-op frame, just over the crowns, is air).
// Each post-op voxel is the mean over supersample^3 sub-points of the voxel (partial volume: a box
// filter of the voxel's extent); a sub-point x_postop is looked up at postop_to_preop * x_postop in
// the fine grid (trilinear), or is titanium / air when it lies inside the implant cylinder. Voxels
// near the implant surface use implant_supersample^3 sub-points.
// Artefacts, in this order: metal streaks in each axial slice the implant crosses (rays from the
// implant's cross-section centre, alternating bright and dark, amplitude streak_hu decaying as
// 1 / (1 + r / 5 mm) from the implant surface), then seeded Gaussian noise, then clamping to
// [kMinHu, kMaxHu].
//
// Frames: the post-op volume is axis-aligned in its own LPS frame "postop_image" (the patient as
// positioned in the post-op scan); x_preop = postop_to_preop * x_postop, the pre-op frame being the
// phantom's image frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "trident/phantom/phantom.hpp"
#include "trident/sdk/volume.hpp"

namespace trident::phantom {

inline constexpr double kTitaniumHu = 3800.0;  // before noise; CBCT metal is near saturation

// The implant as placed: platform centre (entry) and apex, both in the pre-op image frame (mm).
// Its length is |apex - entry|; a flat-ended cylinder of the given diameter.
struct ImplantPlacement {
    Eigen::Vector3d entry_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d apex_mm = Eigen::Vector3d::Zero();
    double diameter_mm = 4.0;
};

enum class PostopContent {
    TITANIUM_IMPLANT,  // the implant in its drilled bed (streaks on)
    DRILLED_CHANNEL,   // the hole only, air (no streaks)
    NOTHING,           // no surgery at all (a scan for the "implant missing" case)
};

struct PostopOptions {
    std::uint64_t seed = 2;   // noise and UIDs
    double voxel_mm = 0.4;    // isotropic, 0.1 .. 2
    double noise_hu = 30.0;   // Gaussian noise standard deviation, 0 .. 500
    // Where the phantom lies in the post-op scanner: x_preop = postop_to_preop * x_postop.
    Eigen::Isometry3d postop_to_preop = Eigen::Isometry3d::Identity();
    // Field of view in the post-op frame (mm): a box of fov_size_mm centred at fov_centre_mm.
    Eigen::Vector3d fov_centre_mm = Eigen::Vector3d(-22.0, 22.0, -6.0);
    Eigen::Vector3d fov_size_mm = Eigen::Vector3d(40.0, 40.0, 32.0);
    PostopContent content = PostopContent::TITANIUM_IMPLANT;
    double titanium_hu = kTitaniumHu;
    double streak_hu = 350.0;  // 0 turns streaks off
    int streak_rays = 9;       // bright rays per slice (as many dark ones between)
    int supersample = 2;       // sub-points per axis for every voxel (1 .. 6)
    int implant_supersample = 5;  // near the implant surface (1 .. 8)
    double source_voxel_mm = 0.25;  // the fine noise-free rendering of the anatomy (0.1 .. 1)
    bool locating_tube = false;     // keep the pre-op locating tube on the jaw
    // Another patient: the anatomy scaled by this factor about the 46 site before it is placed (1 = the
    // pre-op patient). The implant placement is not scaled.
    double anatomy_scale = 1.0;
};

struct PostopTruth {
    std::string series_uid;
    Eigen::Isometry3d postop_to_preop = Eigen::Isometry3d::Identity();
    Eigen::Vector3d entry_preop_mm = Eigen::Vector3d::Zero(), apex_preop_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d entry_postop_mm = Eigen::Vector3d::Zero(), apex_postop_mm = Eigen::Vector3d::Zero();
    double diameter_mm = 0.0;
    PostopContent content = PostopContent::TITANIUM_IMPLANT;
};

struct PostopPhantom {
    trident::Volume volume;  // in the "postop_image" frame
    PostopTruth truth;
};

// `preop` gives the anatomy (its geometry; its seed and noise are not used, its voxel size neither).
// Throws ConfigError("postop options: <field>") on bad options or placement (coincident entry and
// apex, non-positive diameter, a non-rigid postop_to_preop).
PostopPhantom generatePostopPhantom(const PhantomOptions& preop, const ImplantPlacement& actual,
                                    const PostopOptions& options = {});

// A rigid transform from rotations about x, y, z (degrees, applied in that order: R = Rz Ry Rx) and
// a translation (mm): the usual way to say how the patient was repositioned.
Eigen::Isometry3d rigidFromEuler(double rx_deg, double ry_deg, double rz_deg, const Eigen::Vector3d& t_mm);

}  // namespace trident::phantom
