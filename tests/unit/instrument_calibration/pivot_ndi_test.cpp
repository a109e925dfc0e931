// The real recording of ../shared/data/ndi-pivot-recording (SciKit-Surgery test data, BSD): 1151
// poses of a pointer pivoting, from a commercial optical tracker, some of them outliers.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "trident/instrument_calibration/pivot.hpp"
#include "trident/instrument_calibration/pose_io.hpp"

namespace ic = trident::instrument_calibration;
namespace fs = std::filesystem;

namespace {

fs::path recording() { return fs::path(TRIDENT_DATA_DIR) / "ndi-pivot-recording"; }

std::string vec(const Eigen::Vector3d& v) {
    std::ostringstream s;
    s.precision(10);
    s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
    return s.str();
}

// An independent reader: every *.txt file, 16 numbers with operator>>.
std::vector<Eigen::Matrix4d> readIndependently(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".txt") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<Eigen::Matrix4d> out;
    for (const auto& f : files) {
        std::ifstream in(f);
        Eigen::Matrix4d m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) in >> m(r, c);
        EXPECT_TRUE(in) << f;
        out.push_back(m);
    }
    return out;
}

class NdiRecording : public ::testing::Test {
protected:
    void SetUp() override {
        if (!fs::is_directory(recording())) {
            GTEST_SKIP() << "real data folder " << recording() << " is absent (set TRIDENT_DATA_DIR to the folder "
                         << "holding ndi-pivot-recording/); skipping the real-data pivot tests";
        }
        samples_ = ic::readPoseFolder(recording());
        poses_ = ic::posesOf(samples_);
    }
    std::vector<ic::PoseSample> samples_;
    std::vector<Eigen::Isometry3d> poses_;
};

}  // namespace

TEST_F(NdiRecording, ReadsAllPosesInNameOrder) {
    ASSERT_EQ(poses_.size(), 1151u);
    EXPECT_TRUE(std::is_sorted(samples_.begin(), samples_.end(),
                               [](const auto& a, const auto& b) { return a.source < b.source; }));
}

TEST_F(NdiRecording, AlgebraicEqualsAnIndependentLeastSquaresSolve) {
    const auto r = ic::calibratePivot(poses_, {});
    // Independent: the normal equations A^T A x = A^T b of [R_i | -I] x = -t_i, accumulated per
    // pose from independently read matrices, solved with a JacobiSVD.
    const auto matrices = readIndependently(recording());
    ASSERT_EQ(matrices.size(), poses_.size());
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& m : matrices) {
        Eigen::Matrix<double, 3, 6> a;
        a << m.topLeftCorner<3, 3>(), -Eigen::Matrix3d::Identity();
        const Eigen::Vector3d b = -m.topRightCorner<3, 1>();
        ata += a.transpose() * a;
        atb += a.transpose() * b;
    }
    const Eigen::Matrix<double, 6, 1> x =
        Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(ata, Eigen::ComputeFullU | Eigen::ComputeFullV).solve(atb);
    EXPECT_LT((r.tip_offset_mm - x.head<3>()).norm(), 1e-6);
    EXPECT_LT((r.pivot_point_mm - x.tail<3>()).norm(), 1e-6);

    // The RMS, independently.
    double sq = 0.0;
    for (const auto& m : matrices) {
        sq += (m.topLeftCorner<3, 3>() * x.head<3>() + m.topRightCorner<3, 1>() - x.tail<3>()).squaredNorm();
    }
    EXPECT_NEAR(r.rms_mm, std::sqrt(sq / static_cast<double>(matrices.size())), 1e-9);
    EXPECT_EQ(r.samples_used, 1151u);
    EXPECT_EQ(r.samples_rejected, 0u);

    RecordProperty("algebraic_tip_offset_mm", vec(r.tip_offset_mm));
    RecordProperty("algebraic_pivot_point_mm", vec(r.pivot_point_mm));
    RecordProperty("algebraic_rms_mm", std::to_string(r.rms_mm));
    RecordProperty("algebraic_rms_component_mm", vec(r.rms_component_mm));
    RecordProperty("rotation_spread_max_deg", std::to_string(r.rotation_spread.max_deg));
    RecordProperty("rotation_spread_principal_deg", vec(r.rotation_spread.principal_deg));
}

TEST_F(NdiRecording, AlgebraicMatchesThePublishedRegressionValues) {
    // SciKit-Surgery's own regression test on this recording (scikit-surgerybard,
    // tests/test_pivot_calibration.py: one-step least squares) prints the offset, the pivot and a
    // "residual error" that is the per-component RMS, i.e. rms_mm / sqrt(3), rounded to 0.001.
    const auto r = ic::calibratePivot(poses_, {});
    EXPECT_NEAR(r.tip_offset_mm.x(), -14.476, 5e-4);
    EXPECT_NEAR(r.tip_offset_mm.y(), 395.143, 5e-4);
    EXPECT_NEAR(r.tip_offset_mm.z(), -7.558, 5e-4);
    EXPECT_NEAR(r.pivot_point_mm.x(), -805.285, 5e-4);
    EXPECT_NEAR(r.pivot_point_mm.y(), -85.448, 5e-4);
    EXPECT_NEAR(r.rms_mm / std::sqrt(3.0), 1.838, 5e-4);
}

TEST_F(NdiRecording, RobustRemovesTheOutliers) {
    const auto alg = ic::calibratePivot(poses_, {});
    ic::PivotOptions o;
    o.method = ic::PivotMethod::ROBUST;
    const auto r = ic::calibratePivot(poses_, o);
    RecordProperty("robust_samples_rejected", std::to_string(r.samples_rejected));
    RecordProperty("robust_rms_mm", std::to_string(r.rms_mm));
    RecordProperty("robust_rms_component_mm", vec(r.rms_component_mm));
    RecordProperty("robust_tip_offset_mm", vec(r.tip_offset_mm));
    RecordProperty("robust_pivot_point_mm", vec(r.pivot_point_mm));
    RecordProperty("robust_threshold_mm", std::to_string(r.rejection_threshold_mm));
    RecordProperty("robust_iterations", std::to_string(r.iterations));
    std::string removed;
    for (auto i : r.rejected) {
        if (!removed.empty()) removed.push_back(' ');
        removed.append(fs::path(samples_[i].source).filename().string());
    }
    RecordProperty("robust_rejected_files", removed);
    // The README says some poses are outliers: some are removed, far from all, and the fit improves.
    EXPECT_GT(r.samples_rejected, 0u);
    EXPECT_LT(r.samples_rejected, poses_.size() / 5);
    EXPECT_LT(r.rms_mm, alg.rms_mm);
    EXPECT_EQ(r.samples_used + r.samples_rejected, poses_.size());
    // Every rejected pose lies beyond the final threshold, every kept one within it.
    for (const auto& e : r.residuals) EXPECT_EQ(e.used, e.distance_mm <= r.rejection_threshold_mm) << e.index;
    // Deterministic.
    EXPECT_EQ(ic::calibratePivot(poses_, o).rejected, r.rejected);
}

TEST_F(NdiRecording, SphereVariants) {
    const auto alg = ic::calibratePivot(poses_, {});
    for (auto ref : {ic::SphereReference::FIRST_SAMPLE, ic::SphereReference::MEAN}) {
        ic::PivotOptions o;
        o.method = ic::PivotMethod::SPHERE;
        o.sphere_reference = ref;
        const auto r = ic::calibratePivot(poses_, o);
        const std::string name = ref == ic::SphereReference::MEAN ? "sphere_mean" : "sphere_first_sample";
        RecordProperty(name + "_tip_offset_mm", vec(r.tip_offset_mm));
        RecordProperty(name + "_pivot_point_mm", vec(r.pivot_point_mm));
        RecordProperty(name + "_rms_mm", std::to_string(r.rms_mm));
        // The algebraic solution minimises the RMS, so a sphere fit cannot beat it; on this noisy
        // recording (a 395 mm pointer, RMS 3 mm) both stay within a few mm of it.
        EXPECT_GE(r.rms_mm, alg.rms_mm - 1e-9);
        EXPECT_LT(r.rms_mm, 1.25 * alg.rms_mm);
        EXPECT_LT((r.pivot_point_mm - alg.pivot_point_mm).norm(), 10.0);
    }
}
