// PCA line fit of borehole points and the borehole's entry / apex (paper Fig. 11).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "trident/deviation/deviation.hpp"
#include "trident/sdk/errors.hpp"

namespace dv = trident::deviation;
using Eigen::Vector3d;

namespace {

double angleBetween(const Vector3d& a, const Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// n points spread uniformly over [0, length] along `dir` from `start`, with isotropic Gaussian noise.
std::vector<Vector3d> noisyLine(const Vector3d& start, const Vector3d& dir, double length, int n, double sigma,
                                std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<Vector3d> pts;
    for (int i = 0; i < n; ++i) {
        const double t = length * i / (n - 1);
        pts.push_back(start + t * dir + Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    return pts;
}

// RMS direction error (rad) over `trials` noisy fits.
double rmsDirectionError(int n, double length, double sigma, int trials, unsigned seed) {
    std::mt19937 rng(seed);
    const Vector3d dir = Vector3d(0.3, 0.5, -0.8).normalized();
    double ss = 0.0;
    for (int k = 0; k < trials; ++k) {
        const auto fit = dv::fitLine(noisyLine(Vector3d(5, 6, 7), dir, length, n, sigma, rng));
        const double e = angleBetween(fit.direction, dir);
        ss += e * e;
    }
    return std::sqrt(ss / trials);
}

}  // namespace

TEST(LineFit, ExactPointsGiveTheLine) {
    const Vector3d start(1, 2, 3), dir = Vector3d(1, -2, 0.5).normalized();
    std::vector<Vector3d> pts;
    for (double t : {0.0, 1.0, 2.5, 7.0, 9.0}) pts.push_back(start + t * dir);
    const auto fit = dv::fitLine(pts);
    EXPECT_EQ(fit.points, 5);
    EXPECT_NEAR(fit.rms_mm, 0.0, 1e-9);
    EXPECT_LT(angleBetween(fit.direction, dir), 1e-9);  // oriented from the first to the last point
    EXPECT_NEAR(fit.direction.norm(), 1.0, 1e-12);
    EXPECT_NEAR(((fit.centroid - start) - (fit.centroid - start).dot(dir) * dir).norm(), 0.0, 1e-9);
    std::reverse(pts.begin(), pts.end());
    EXPECT_LT(angleBetween(dv::fitLine(pts).direction, -dir), 1e-9);
}

TEST(LineFit, DirectionErrorScalesAsSigmaOverSqrtNTimesLength) {
    // Perpendicular noise sigma on n points spread uniformly over length L: each of the two tilt
    // components has std sigma / (sqrt(n) * L / sqrt(12)), so the RMS angle is sqrt(2) times that.
    const double sigma = 0.05, length = 20.0;
    const int n = 100, trials = 400;
    const auto predicted = [&](int nn, double ll) { return std::sqrt(2.0) * sigma * std::sqrt(12.0) / (std::sqrt(nn) * ll); };
    const double base = rmsDirectionError(n, length, sigma, trials, 1);
    EXPECT_NEAR(base / predicted(n, length), 1.0, 0.15) << base << " rad vs " << predicted(n, length);
    const double four_n = rmsDirectionError(4 * n, length, sigma, trials, 2);
    EXPECT_NEAR(base / four_n, 2.0, 0.3);
    const double half_l = rmsDirectionError(n, length / 2, sigma, trials, 3);
    EXPECT_NEAR(half_l / base, 2.0, 0.3);
}

TEST(LineFit, RmsIsThePerpendicularDistance) {
    // Points on the wall of a 1.2 mm radius cylinder (rings at several depths): the axis is the
    // cylinder's and every point is 1.2 mm from it.
    const Vector3d start(0, 0, 0), dir = Vector3d(0, 0.6, -0.8);
    const Vector3d e1 = dir.unitOrthogonal(), e2 = dir.cross(e1);
    std::vector<Vector3d> pts;
    for (double t = 0; t <= 10.0; t += 2.0) {
        for (int k = 0; k < 8; ++k) {
            const double a = 2 * 3.14159265358979 * k / 8 + t;
            pts.push_back(start + t * dir + 1.2 * (std::cos(a) * e1 + std::sin(a) * e2));
        }
    }
    const auto fit = dv::fitLine(pts);
    EXPECT_NEAR(fit.rms_mm, 1.2, 1e-9);
    EXPECT_LT(angleBetween(fit.direction, dir), 1e-9);
    const auto [entry, apex] = dv::boreholeEndpoints(pts, start, start + 8.0 * dir);
    EXPECT_NEAR((entry - start).norm(), 0.0, 1e-9);
    EXPECT_NEAR((apex - (start + 10.0 * dir)).norm(), 0.0, 1e-9);
}

TEST(LineFit, RefusesTooFewCoincidentOrShapelessPoints) {
    EXPECT_THROW(dv::fitLine({}), trident::ConfigError);
    EXPECT_THROW(dv::fitLine({Vector3d(1, 2, 3)}), trident::ConfigError);
    EXPECT_THROW(dv::fitLine({Vector3d(1, 2, 3), Vector3d(1, 2, 3), Vector3d(1, 2, 3)}), trident::ConfigError);
    EXPECT_THROW(dv::fitLine({Vector3d(0, 0, 0), Vector3d(std::numeric_limits<double>::infinity(), 0, 0)}),
                 trident::ConfigError);
    // A square of points has no dominant direction.
    EXPECT_THROW(dv::fitLine({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(0, 1, 0)}),
                 trident::ConfigError);
    EXPECT_NO_THROW(dv::fitLine({Vector3d(0, 0, 0), Vector3d(0, 0, 1)}));
}

TEST(Borehole, EndpointsAreOrientedLikeThePlanAndClippedToThePoints) {
    std::mt19937 rng(7);
    const Vector3d planned_entry(10, 10, 10), planned_dir = Vector3d(0, 0, -1);
    const Vector3d planned_apex = planned_entry + 10 * planned_dir;
    // The drilled hole: 0.4 mm off, tilted 2 degrees, 11 mm deep; points listed apex first, shuffled.
    const Vector3d actual_entry = planned_entry + Vector3d(0.4, 0, 0);
    const Vector3d actual_dir = Eigen::AngleAxisd(2.0 * 3.14159265358979 / 180, Vector3d::UnitY()) * planned_dir;
    std::vector<Vector3d> pts;
    for (int i = 0; i <= 22; ++i) pts.push_back(actual_entry + (11.0 - 0.5 * i) * actual_dir);
    std::shuffle(pts.begin() + 1, pts.end() - 1, rng);
    const auto [entry, apex] = dv::boreholeEndpoints(pts, planned_entry, planned_apex);
    EXPECT_NEAR((entry - actual_entry).norm(), 0.0, 1e-9);
    EXPECT_NEAR((apex - (actual_entry + 11.0 * actual_dir)).norm(), 0.0, 1e-9);
    const auto d = dv::computeDeviation(planned_entry, planned_apex, entry, apex);
    EXPECT_NEAR(d.entry_mm, 0.4, 1e-9);
    EXPECT_NEAR(d.angle_deg, 2.0, 1e-7);
    EXPECT_GT(d.depth_mm, 0.9);  // 11 mm drilled for a 10 mm plan, tilted: 11 cos 2deg - 10
    EXPECT_NEAR(d.depth_mm, 11.0 * std::cos(2.0 * 3.14159265358979 / 180) - 10.0, 1e-9);
    EXPECT_THROW(dv::boreholeEndpoints(pts, planned_entry, planned_entry), trident::ConfigError);
}
