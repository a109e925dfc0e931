#pragma once
// The ITK side of the rigid registration, behind plain data: ITK 5.2 bundles its own Eigen 3.3,
// which cannot share a translation unit with the system Eigen 3.4 that Trident's headers use. So
// itk_bridge.cpp includes ITK and nothing of Eigen, and rigid.cpp includes Eigen and nothing of ITK.
#include <cstdint>
#include <string>
#include <vector>

namespace trident::postop_evaluation::detail {

struct PlainVolume {
    int dims[3] = {0, 0, 0};
    double spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0};
    double direction[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
    const std::int16_t* voxels = nullptr;
    const unsigned char* excluded = nullptr;  // 1 = masked out of the metric (metal), per voxel
};

// x_moving = matrix * x_fixed + offset (row-major 3x3).
struct PlainRigid {
    double matrix[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double offset[3] = {0, 0, 0};
};

struct ItkSettings {
    int histogram_bins = 48;
    double sampling_fraction = 0.08;
    std::uint32_t seed = 1;
    std::vector<int> shrink_factors;
    std::vector<double> smoothing_sigmas_mm;
    double learning_rate = 2.0, min_step = 0.005;
    int max_iterations = 200;
    double rotation_centre[3] = {0, 0, 0};  // the versor's centre (fixed frame)
};

struct ItkOutcome {
    PlainRigid transform, last_level_start;
    double metric = 0.0;
    std::vector<double> level_metrics;
    std::vector<int> level_iterations;
    bool converged = false;
    std::string stop_condition;
    std::string error;  // non-empty: ITK threw (e.g. too few samples inside the moving image)
};

// CenteredTransformInitializer (MOMENTS) on the two bone-weight images (same grids as the
// volumes, float per voxel): the centre of mass translation, identity rotation.
PlainRigid momentsInitialisation(const PlainVolume& fixed, const std::vector<float>& fixed_weight,
                                 const PlainVolume& moving, const std::vector<float>& moving_weight);

// ImageRegistrationMethodv4 with Mattes MI, VersorRigid3D and regular-step gradient descent.
ItkOutcome registerItk(const PlainVolume& fixed, const PlainVolume& moving, const PlainRigid& initial,
                       const ItkSettings& settings);

}  // namespace trident::postop_evaluation::detail
