#include "trident/triangulation/triangulate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <set>

namespace trident::triangulation {
namespace {

using camera::CameraModel;

TriangulatedPoint failure(TriangulationStatus status, std::string message) {
    TriangulatedPoint r;
    r.status = status;
    r.message = std::move(message);
    return r;
}

// Input checks shared by the linear and the full solver; empty optional when fine.
std::optional<TriangulatedPoint> checkInput(const std::vector<CameraModel>& cameras,
                                            const std::vector<Observation>& obs) {
    if (obs.size() < 2) {
        return failure(TriangulationStatus::TOO_FEW_VIEWS,
                       "triangulation needs at least 2 views, got " + std::to_string(obs.size()));
    }
    std::set<std::size_t> seen;
    for (const auto& o : obs) {
        if (o.camera >= cameras.size()) {
            return failure(TriangulationStatus::INVALID_INPUT, "camera index " + std::to_string(o.camera) +
                                                                   " out of range (" + std::to_string(cameras.size()) +
                                                                   " cameras)");
        }
        if (!seen.insert(o.camera).second) {
            return failure(TriangulationStatus::INVALID_INPUT,
                           "camera '" + cameras[o.camera].name() + "' observed more than once");
        }
        if (!o.pixel.allFinite()) {
            return failure(TriangulationStatus::INVALID_INPUT,
                           "non-finite pixel for camera '" + cameras[o.camera].name() + "'");
        }
    }
    return std::nullopt;
}

struct Linear {
    bool ok = false;
    std::string message;
    Eigen::Vector3d X = Eigen::Vector3d::Zero();
};

// Homogeneous DLT: each view gives x' P3 - P1 = 0 and y' P3 - P2 = 0 with P = [R | t] acting on
// normalised (undistorted) coordinates; the world is centred on the cameras' centroid and scaled
// by their spread, and every row is scaled to unit length, for conditioning.
Linear dlt(const std::vector<CameraModel>& cameras, const std::vector<Observation>& obs, double min_conditioning) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& o : obs) c += cameras[o.camera].center();
    c /= static_cast<double>(obs.size());
    double spread = 0.0;
    for (const auto& o : obs) spread += (cameras[o.camera].center() - c).norm();
    spread /= static_cast<double>(obs.size());
    const double s = 1.0 / (spread > 1e-9 ? spread : 1000.0);

    Eigen::MatrixXd A(2 * static_cast<Eigen::Index>(obs.size()), 4);
    for (std::size_t i = 0; i < obs.size(); ++i) {
        const CameraModel& cam = cameras[obs[i].camera];
        const Eigen::Vector3d ray = cam.normalizedRay(obs[i].pixel);
        // X = c + X~ / s  =>  R X + t ~ [R | s (R c + t)] (X~, 1).
        Eigen::Matrix<double, 3, 4> P;
        P << cam.R(), s * (cam.R() * c + cam.t());
        const Eigen::RowVector4d r0 = ray.x() * P.row(2) - P.row(0);
        const Eigen::RowVector4d r1 = ray.y() * P.row(2) - P.row(1);
        A.row(2 * static_cast<Eigen::Index>(i)) = r0 / r0.norm();
        A.row(2 * static_cast<Eigen::Index>(i) + 1) = r1 / r1.norm();
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    if (!(sv(2) > min_conditioning * sv(0))) {
        return {false, "degenerate geometry: the viewing rays (nearly) coincide (singular value ratio " +
                           std::to_string(sv(2) / sv(0)) + ")", {}};
    }
    const Eigen::Vector4d h = svd.matrixV().col(3);
    if (!(std::abs(h(3)) > 1e-12 * h.head<3>().norm())) {
        return {false, "degenerate geometry: the viewing rays are parallel (point at infinity)", {}};
    }
    return {true, {}, c + h.head<3>() / (h(3) * s)};
}

std::optional<std::string> behind(const std::vector<CameraModel>& cameras, const std::vector<Observation>& obs,
                                  const Eigen::Vector3d& X, double min_depth) {
    for (const auto& o : obs) {
        const CameraModel& cam = cameras[o.camera];
        if (!cam.isInFront(X, min_depth)) {
            return "the point is not in front of camera '" + cam.name() + "' (depth " +
                   std::to_string(cam.toCamera(X).z()) + " mm)";
        }
    }
    return std::nullopt;
}

double cost(const std::vector<CameraModel>& cameras, const std::vector<Observation>& obs, const Eigen::Vector3d& X) {
    double sum = 0.0;
    for (const auto& o : obs) sum += (o.pixel - cameras[o.camera].project(X)).squaredNorm();
    return sum;
}

}  // namespace

std::string_view toString(TriangulationStatus s) {
    switch (s) {
        case TriangulationStatus::OK: return "ok";
        case TriangulationStatus::TOO_FEW_VIEWS: return "too_few_views";
        case TriangulationStatus::INVALID_INPUT: return "invalid_input";
        case TriangulationStatus::BEHIND_CAMERA: return "behind_camera";
        case TriangulationStatus::DEGENERATE: return "degenerate";
        case TriangulationStatus::NOT_CONVERGED: return "not_converged";
    }
    return "unknown";
}

std::optional<Eigen::Vector3d> triangulateLinear(const std::vector<CameraModel>& cameras,
                                                 const std::vector<Observation>& obs) {
    if (checkInput(cameras, obs)) return std::nullopt;
    const Linear lin = dlt(cameras, obs, TriangulationOptions{}.min_conditioning);
    if (!lin.ok) return std::nullopt;
    return lin.X;
}

TriangulatedPoint triangulate(const std::vector<CameraModel>& cameras, const std::vector<Observation>& obs,
                              const TriangulationOptions& opt) {
    if (auto bad = checkInput(cameras, obs)) return *bad;
    const Linear lin = dlt(cameras, obs, opt.min_conditioning);
    if (!lin.ok) return failure(TriangulationStatus::DEGENERATE, lin.message);
    if (auto why = behind(cameras, obs, lin.X, opt.min_depth_mm)) {
        auto r = failure(TriangulationStatus::BEHIND_CAMERA, *why);
        r.point = lin.X;
        return r;
    }

    // Gauss-Newton on the distorted-pixel reprojection error, with step halving so that the cost
    // never increases and the point stays in front of every camera.
    TriangulatedPoint r;
    Eigen::Vector3d X = lin.X;
    double f = cost(cameras, obs, X);
    while (r.iterations < opt.max_iterations) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        for (const auto& o : obs) {
            CameraModel::Jacobian J;
            const Eigen::Vector2d res = o.pixel - cameras[o.camera].project(X, J);
            H += J.transpose() * J;
            g += J.transpose() * res;
        }
        const Eigen::Vector3d delta = H.ldlt().solve(g);
        ++r.iterations;
        if (!delta.allFinite()) break;
        double step = 1.0, fn = f;
        Eigen::Vector3d Xn = X;
        bool accepted = false;
        for (int k = 0; k < 30; ++k, step *= 0.5) {
            Xn = X + step * delta;
            if (!behind(cameras, obs, Xn, opt.min_depth_mm) && (fn = cost(cameras, obs, Xn)) <= f) {
                accepted = true;
                break;
            }
        }
        if (!accepted) {
            // No decrease along the Gauss-Newton direction: at the (numerical) minimum if it is tiny.
            r.converged = delta.norm() < 1e-6;
            break;
        }
        X = Xn;
        f = fn;
        if (step * delta.norm() < opt.step_tolerance_mm) {
            r.converged = true;
            break;
        }
    }

    // Residuals, RMS and covariance at the solution.
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    double sum = 0.0;
    for (const auto& o : obs) {
        CameraModel::Jacobian J;
        const Eigen::Vector2d res = o.pixel - cameras[o.camera].project(X, J);
        H += J.transpose() * J;
        sum += res.squaredNorm();
        r.residuals.push_back({o.camera, res});
    }
    r.point = X;
    r.rms_px = std::sqrt(sum / static_cast<double>(obs.size()));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
    const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
    if (!(ev(0) > opt.min_conditioning * ev(2))) {
        r.status = TriangulationStatus::DEGENERATE;
        r.message = "degenerate geometry: the depth along the rays is not determined (J^T J is singular)";
        return r;
    }
    r.covariance = opt.sigma_px * opt.sigma_px *
                   (eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose());
    if (r.converged) {
        r.status = TriangulationStatus::OK;
    } else {
        r.status = TriangulationStatus::NOT_CONVERGED;
        r.message = "Gauss-Newton did not converge in " + std::to_string(r.iterations) + " iterations";
    }
    return r;
}

}  // namespace trident::triangulation
