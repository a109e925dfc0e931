#include "bundle_adjustment.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <memory>

namespace trident::camera_calibration::detail {

namespace {

BaResult solve(ceres::Problem& problem, ceres::LinearSolverType linear_solver, int max_iterations) {
    ceres::Solver::Options options;
    options.linear_solver_type = linear_solver;
    options.max_num_iterations = max_iterations;
    options.function_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    options.gradient_tolerance = 1e-14;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    BaResult r;
    r.iterations = static_cast<int>(summary.iterations.size());
    r.usable = summary.IsSolutionUsable();
    r.summary = summary.BriefReport();
    return r;
}

// World point -> camera (camera pose, eqs. 1-3) -> distorted pixel.
template <typename T>
void projectWorldPoint(const T* intr, const T* cam, const T* Xw, T* uv) {
    T Xc[3];
    ceres::AngleAxisRotatePoint(cam, Xw, Xc);
    for (int i = 0; i < 3; ++i) Xc[i] += cam[3 + i];
    const T x = Xc[0] / Xc[2], y = Xc[1] / Xc[2];
    const T r2 = x * x + y * y;
    const T radial = T(1) + intr[4] * r2 + intr[5] * r2 * r2 + intr[8] * r2 * r2 * r2;
    const T xd = x * radial + T(2) * intr[6] * x * y + intr[7] * (r2 + T(2) * x * x);
    const T yd = y * radial + intr[6] * (r2 + T(2) * y * y) + T(2) * intr[7] * x * y;
    uv[0] = intr[0] * xd + intr[2];
    uv[1] = intr[1] * yd + intr[3];
}

// Board point -> world (board pose) -> distorted pixel.
template <typename T>
void projectPoint(const T* intr, const T* cam, const T* board, const double* X, T* uv) {
    const T Xb[3] = {T(X[0]), T(X[1]), T(X[2])};
    T Xw[3];
    ceres::AngleAxisRotatePoint(board, Xb, Xw);
    for (int i = 0; i < 3; ++i) Xw[i] += board[3 + i];
    projectWorldPoint(intr, cam, Xw, uv);
}

// LED at `offset` mm along the wand: X = p + offset d, |d| = 1 (the wand length is exact).
template <typename T>
void projectWandLed(const T* intr, const T* cam, const T* p, const T* d, double offset, T* uv) {
    const T Xw[3] = {p[0] + T(offset) * d[0], p[1] + T(offset) * d[1], p[2] + T(offset) * d[2]};
    projectWorldPoint(intr, cam, Xw, uv);
}

struct Reprojection {
    double u, v, X[3];
    template <typename T>
    bool operator()(const T* intr, const T* cam, const T* board, T* residual) const {
        T uv[2];
        projectPoint(intr, cam, board, X, uv);
        residual[0] = uv[0] - T(u);
        residual[1] = uv[1] - T(v);
        return true;
    }
};

struct WandReprojection {
    double u, v, offset;
    template <typename T>
    bool operator()(const T* intr, const T* cam, const T* p, const T* d, T* residual) const {
        T uv[2];
        projectWandLed(intr, cam, p, d, offset, uv);
        residual[0] = uv[0] - T(u);
        residual[1] = uv[1] - T(v);
        return true;
    }
};

}  // namespace

void project(const BaCamera& camera, const std::array<double, 6>& view, const BaObservation& obs, double& u,
             double& v) {
    const double X[3] = {obs.X, obs.Y, obs.Z};
    double uv[2];
    projectPoint(camera.intrinsics, camera.pose, view.data(), X, uv);
    u = uv[0];
    v = uv[1];
}

BaResult bundleAdjust(std::vector<BaCamera>& cameras, std::vector<std::array<double, 6>>& views,
                      const std::vector<BaObservation>& observations, double huber_px, bool fix_k3,
                      int max_iterations) {
    ceres::Problem problem;
    std::vector<bool> used_cam(cameras.size(), false);
    for (const auto& o : observations) {
        auto* cost = new ceres::AutoDiffCostFunction<Reprojection, 2, 9, 6, 6>(
            new Reprojection{o.u, o.v, {o.X, o.Y, o.Z}});
        problem.AddResidualBlock(cost, new ceres::HuberLoss(huber_px), cameras[o.camera].intrinsics,
                                 cameras[o.camera].pose, views[o.view].data());
        used_cam[o.camera] = true;
    }
    for (std::size_t c = 0; c < cameras.size(); ++c) {
        if (!used_cam[c]) continue;
        if (cameras[c].world) problem.SetParameterBlockConstant(cameras[c].pose);
        if (fix_k3) problem.SetManifold(cameras[c].intrinsics, new ceres::SubsetManifold(9, {8}));
    }
    return solve(problem, ceres::DENSE_SCHUR, max_iterations);
}

void projectWand(const BaCamera& camera, const std::array<double, 6>& wand, double offset_mm, double& u, double& v) {
    double uv[2];
    projectWandLed(camera.intrinsics, camera.pose, wand.data(), wand.data() + 3, offset_mm, uv);
    u = uv[0];
    v = uv[1];
}

BaResult bundleAdjustWand(std::vector<BaCamera>& cameras, std::vector<std::array<double, 6>>& wands,
                          const std::vector<double>& led_offsets_mm, const std::vector<WandBaObservation>& observations,
                          double huber_px, bool refine_intrinsics, int max_iterations) {
    ceres::Problem problem;
    std::vector<bool> used_cam(cameras.size(), false), used_wand(wands.size(), false);
    for (const auto& o : observations) {
        auto* cost = new ceres::AutoDiffCostFunction<WandReprojection, 2, 9, 6, 3, 3>(
            new WandReprojection{o.u, o.v, led_offsets_mm[static_cast<std::size_t>(o.led)]});
        auto& w = wands[static_cast<std::size_t>(o.frame)];
        problem.AddResidualBlock(cost, new ceres::HuberLoss(huber_px), cameras[o.camera].intrinsics,
                                 cameras[o.camera].pose, w.data(), w.data() + 3);
        used_cam[o.camera] = true;
        used_wand[static_cast<std::size_t>(o.frame)] = true;
    }
    for (std::size_t f = 0; f < wands.size(); ++f) {
        if (used_wand[f]) problem.SetManifold(wands[f].data() + 3, new ceres::SphereManifold<3>());
    }
    for (std::size_t c = 0; c < cameras.size(); ++c) {
        if (!used_cam[c]) continue;
        if (cameras[c].world) problem.SetParameterBlockConstant(cameras[c].pose);
        // Wand points constrain fx, fy, cx, cy, k1, k2; tangential terms and k3 stay as given.
        if (refine_intrinsics) problem.SetManifold(cameras[c].intrinsics, new ceres::SubsetManifold(9, {6, 7, 8}));
        else problem.SetParameterBlockConstant(cameras[c].intrinsics);
    }
    return solve(problem, ceres::SPARSE_SCHUR, max_iterations);
}

}  // namespace trident::camera_calibration::detail
