// Round trip: small CT series written with DCMTK (known geometry, analytic HU field) read back.
// GCC 12 warns falsely on `"literal" + std::string` at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <dcmtk/dcmdata/dcrleerg.h>
#include <dcmtk/dcmjpeg/djencode.h>
#include <dcmtk/dcmjpls/djencode.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "dicom_writer.hpp"
#include "trident/dicom/series.hpp"
#include "trident/sdk/errors.hpp"

namespace fs = std::filesystem;
using trident::test::SliceSpec;
using trident::test::linearField;

namespace {

class DicomSeries : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("trident_dicom_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    // A stack of `n` slices from `origin`, `step` apart (a vector: it may be off the normal).
    std::vector<SliceSpec> stack(int n, const Eigen::Vector3d& origin, const Eigen::Vector3d& step,
                                 const Eigen::Matrix3d& rot = Eigen::Matrix3d::Identity()) const {
        std::vector<SliceSpec> s(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) {
            auto& sl = s[static_cast<std::size_t>(k)];
            sl.row = rot.col(0);
            sl.col = rot.col(1);
            sl.position = origin + k * step;
            sl.instance = k + 1;
        }
        return s;
    }
    // Written in a shuffled order under shuffled names.
    void write(const std::vector<SliceSpec>& slices, E_TransferSyntax xfer = EXS_LittleEndianExplicit) const {
        std::vector<std::size_t> order(slices.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::shuffle(order.begin(), order.end(), std::mt19937(7));
        for (std::size_t i = 0; i < order.size(); ++i) {
            trident::test::writeSlice(dir_ / ("im" + std::to_string(i) + ".dcm"), slices[order[i]], linearField, xfer);
        }
    }

    fs::path dir_;
};

Eigen::Vector3d lps(const trident::Volume& v, double i, double j, double k) {
    return v.origin + v.direction * v.spacing.asDiagonal() * Eigen::Vector3d(i, j, k);
}

std::int16_t at(const trident::Volume& v, int i, int j, int k) {
    return v.voxels[(static_cast<std::size_t>(k) * v.dims.y() + j) * v.dims.x() + i];
}

// Largest |volume - field| over the voxels that are not padding; counts the compared voxels.
double maxFieldError(const trident::Volume& v, int& compared, std::int16_t pad = -1024) {
    double worst = 0;
    compared = 0;
    for (int k = 0; k < v.dims.z(); ++k)
        for (int j = 0; j < v.dims.y(); ++j)
            for (int i = 0; i < v.dims.x(); ++i) {
                const auto value = at(v, i, j, k);
                if (value == pad) continue;
                ++compared;
                worst = std::max(worst, std::abs(value - linearField(lps(v, i, j, k))));
            }
    return worst;
}

bool hasWarning(const std::vector<std::string>& w, const std::string& what) {
    return std::any_of(w.begin(), w.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; });
}

Eigen::Matrix3d oblique() {
    return (Eigen::AngleAxisd(0.35, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()) *
            Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
}

}  // namespace

TEST_F(DicomSeries, ObliqueRegularSeriesKeepsItsGeometry) {
    const Eigen::Matrix3d rot = oblique();
    const Eigen::Vector3d origin(-20.0, 35.0, 12.5);
    write(stack(6, origin, 2.5 * rot.col(2), rot));
    const auto series = trident::dicom::scanFolder(dir_);
    ASSERT_EQ(series.size(), 1u);
    const auto& s = series[0];
    EXPECT_TRUE(s.refusal.empty()) << s.refusal;
    EXPECT_FALSE(s.resampled);
    EXPECT_EQ(s.dims, Eigen::Vector3i(16, 12, 6));
    EXPECT_EQ(s.slices, 6);
    EXPECT_NEAR(s.min_slice_gap_mm, 2.5, 1e-6);
    EXPECT_NEAR(s.max_slice_gap_mm, 2.5, 1e-6);
    EXPECT_NEAR(s.gantry_tilt_deg, 0.0, 1e-6);
    EXPECT_EQ(s.modality, "CT");
    EXPECT_EQ(s.series_uid, "1.2.826.0.1.3680043.2.1125.99.1");

    const auto v = trident::dicom::loadSeries(dir_);
    EXPECT_EQ(v.dims, Eigen::Vector3i(16, 12, 6));
    EXPECT_TRUE(v.spacing.isApprox(Eigen::Vector3d(0.8, 0.6, 2.5), 1e-9));
    EXPECT_TRUE(v.origin.isApprox(origin, 1e-9));
    EXPECT_TRUE(v.direction.isApprox(rot, 1e-8)) << v.direction;
    ASSERT_EQ(v.voxels.size(), 16u * 12u * 6u);
    int n = 0;
    // Stored values are the field rounded at the voxel centres; the grid is the one fitted to the positions
    // as written (10 digits), within 1e-8 mm of them.
    EXPECT_LE(maxFieldError(v, n), 0.5 + 1e-6);
    EXPECT_EQ(n, 16 * 12 * 6);
    // HU range from the field at the corners (linear: extremes at corners).
    double lo = 1e9, hi = -1e9;
    for (int c = 0; c < 8; ++c) {
        const double f = linearField(lps(v, (c & 1) * 15, ((c >> 1) & 1) * 11, ((c >> 2) & 1) * 5));
        lo = std::min(lo, f);
        hi = std::max(hi, f);
    }
    EXPECT_NEAR(s.hu_min, lo, 0.5);
    EXPECT_NEAR(s.hu_max, hi, 0.5);
}

TEST_F(DicomSeries, MissingSliceIsReportedAndFilledOnARegularGrid) {
    auto slices = stack(7, Eigen::Vector3d(5, -3, -40), Eigen::Vector3d(0, 0, 2.0));
    slices.erase(slices.begin() + 3);
    write(slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_TRUE(hasWarning(info.warnings, "missing slices: about 1")) << ::testing::PrintToString(info.warnings);
    EXPECT_TRUE(info.resampled);
    EXPECT_NEAR(info.min_slice_gap_mm, 2.0, 1e-6);
    EXPECT_NEAR(info.max_slice_gap_mm, 4.0, 1e-6);
    const auto v = trident::dicom::loadSeries(dir_);
    EXPECT_EQ(v.dims, Eigen::Vector3i(16, 12, 7));
    EXPECT_NEAR(v.spacing.z(), 2.0, 1e-9);
    EXPECT_TRUE(v.origin.isApprox(Eigen::Vector3d(5, -3, -40), 1e-9));
    int n = 0;
    EXPECT_LE(maxFieldError(v, n), 1.0);
    EXPECT_EQ(n, 16 * 12 * 7);
    EXPECT_TRUE(hasWarning(v.warnings, "resampled onto a regular grid"));

    trident::dicom::LoadOptions strict;
    strict.allow_resample = false;
    try {
        (void)trident::dicom::loadSeries(dir_, "", strict);
        FAIL() << "uneven series loaded with resampling disabled";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("uneven slice spacing"), std::string::npos) << e.what();
    }
}

TEST_F(DicomSeries, DuplicatePositionKeepsTheFirstInstance) {
    auto slices = stack(4, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1.5));
    write(slices);
    SliceSpec dup = slices[2];
    dup.instance = 9;
    trident::test::writeSlice(dir_ / "dup.dcm", dup, [](const Eigen::Vector3d&) { return 2000.0; });
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_EQ(info.slices, 5);
    EXPECT_TRUE(hasWarning(info.warnings, "duplicate slice positions: 1")) << ::testing::PrintToString(info.warnings);
    EXPECT_TRUE(hasWarning(info.warnings, "dup.dcm"));
    EXPECT_FALSE(info.resampled);
    const auto v = trident::dicom::loadSeries(dir_);
    EXPECT_EQ(v.dims, Eigen::Vector3i(16, 12, 4));
    int n = 0;
    EXPECT_LE(maxFieldError(v, n), 0.5);
    EXPECT_EQ(n, 16 * 12 * 4);
}

TEST_F(DicomSeries, GantryTiltIsMeasuredAndTheShearRemoved) {
    const double tilt = 15.0 * M_PI / 180.0;
    // Axial slices whose origins step 2 mm in z and 2 tan(15 deg) mm in y: a sheared stack.
    write(stack(8, Eigen::Vector3d(-6, -4, 10), Eigen::Vector3d(0, 2.0 * std::tan(tilt), 2.0)));
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_NEAR(info.gantry_tilt_deg, 15.0, 1e-3);
    EXPECT_TRUE(info.resampled);
    EXPECT_TRUE(hasWarning(info.warnings, "gantry tilt"));
    const auto v = trident::dicom::loadSeries(dir_);
    EXPECT_TRUE(v.direction.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(v.spacing.z(), 2.0, 1e-9);
    // The grid covers every slice: y from the first origin to the last slice's far edge.
    const double shift = 7 * 2.0 * std::tan(tilt);
    EXPECT_NEAR(v.origin.y(), -4.0, 1e-9);
    EXPECT_GE(v.origin.y() + (v.dims.y() - 1) * v.spacing.y(), -4.0 + shift + 11 * 0.6 - 1e-9);
    int n = 0;
    EXPECT_LE(maxFieldError(v, n), 1.0);
    EXPECT_GE(n, 16 * 12 * 8);  // every acquired sample position is in the grid
    // Without shear removal, voxel (i, j, 7) would hold the last slice's pixel (i, j); it does not.
    EXPECT_GT(std::abs(at(v, 3, 3, 7) - linearField(Eigen::Vector3d(-6 + 3 * 0.8, -4 + 3 * 0.6, 24))), 5.0);

    trident::dicom::LoadOptions strict;
    strict.allow_resample = false;
    EXPECT_THROW((void)trident::dicom::loadSeries(dir_, "", strict), trident::ConfigError);
    const auto refused = trident::dicom::scan(dir_, strict).series.at(0);
    EXPECT_NE(refused.refusal.find("gantry tilt 15.00 deg"), std::string::npos) << refused.refusal;
}

TEST_F(DicomSeries, MixedOrientationsAreRefused) {
    auto slices = stack(3, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
    slices[1].row = Eigen::Vector3d::UnitY();
    slices[1].col = Eigen::Vector3d::UnitZ();
    write(slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_NE(info.refusal.find("mixed orientations"), std::string::npos) << info.refusal;
    try {
        (void)trident::dicom::loadSeries(dir_);
        FAIL() << "mixed orientations loaded";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("mixed orientations"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
    }
}

TEST_F(DicomSeries, EnhancedMultiFrameCt) {
    const Eigen::Matrix3d rot = oblique();
    auto slices = stack(5, Eigen::Vector3d(1, 2, 3), 1.25 * rot.col(2), rot);
    std::reverse(slices.begin(), slices.end());  // frames stored top-down
    for (std::size_t k = 0; k < slices.size(); ++k) slices[k].intercept = -1000.0 - 10.0 * static_cast<double>(k);
    trident::test::writeEnhanced(dir_ / "enhanced.dcm", slices, linearField);
    const auto v = trident::dicom::loadSeries(dir_ / "enhanced.dcm");
    EXPECT_EQ(v.dims, Eigen::Vector3i(16, 12, 5));
    EXPECT_TRUE(v.origin.isApprox(Eigen::Vector3d(1, 2, 3), 1e-9)) << v.origin.transpose();
    EXPECT_TRUE(v.direction.isApprox(rot, 1e-8));
    EXPECT_NEAR(v.spacing.z(), 1.25, 1e-9);
    int n = 0;
    EXPECT_LE(maxFieldError(v, n), 0.5);
    EXPECT_EQ(n, 16 * 12 * 5);
}

TEST_F(DicomSeries, CompressedTransferSyntaxesDecodeToTheSameVolume) {
    DcmRLEEncoderRegistration::registerCodecs();
    DJLSEncoderRegistration::registerCodecs();
    DJEncoderRegistration::registerCodecs();
    const auto slices = stack(3, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 3.0));
    write(slices);
    const auto reference = trident::dicom::loadSeries(dir_);
    for (const E_TransferSyntax xfer : {EXS_RLELossless, EXS_JPEGLSLossless, EXS_JPEGProcess14SV1}) {
        SCOPED_TRACE(DcmXfer(xfer).getXferName());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        write(slices, xfer);
        const auto info = trident::dicom::scanFolder(dir_).at(0);
        EXPECT_NE(info.transfer_syntax.find(DcmXfer(xfer).getXferID()), std::string::npos) << info.transfer_syntax;
        const auto v = trident::dicom::loadSeries(dir_);
        EXPECT_EQ(v.dims, reference.dims);
        EXPECT_EQ(v.voxels, reference.voxels);
    }
}

TEST_F(DicomSeries, SeriesSelectionAndErrors) {
    auto a = stack(4, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
    auto b = stack(2, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 2));
    for (auto& s : b) s.series_uid = "1.2.3.4.2";
    write(a);
    for (std::size_t k = 0; k < b.size(); ++k) trident::test::writeSlice(dir_ / ("b" + std::to_string(k)), b[k], linearField);
    std::ofstream(dir_ / "notes.txt") << "not a DICOM file\n";
    const auto scan = trident::dicom::scan(dir_);
    ASSERT_EQ(scan.series.size(), 2u);
    EXPECT_EQ(scan.series[0].slices, 4);  // largest first
    ASSERT_EQ(scan.skipped.size(), 1u);
    EXPECT_EQ(scan.skipped[0].file.filename(), "notes.txt");
    EXPECT_EQ(trident::dicom::loadSeries(dir_).dims.z(), 4);
    EXPECT_EQ(trident::dicom::loadSeries(dir_, "1.2.3.4.2").dims.z(), 2);
    EXPECT_THROW((void)trident::dicom::loadSeries(dir_, "9.9.9"), trident::ConfigError);
    EXPECT_THROW((void)trident::dicom::loadSeries(dir_ / "absent"), trident::ConfigError);
    try {
        (void)trident::dicom::loadSeries(dir_ / "notes.txt");
        FAIL();
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("notes.txt"), std::string::npos) << e.what();
    }
    const auto j = trident::dicom::toJson(scan);
    EXPECT_EQ(j["series"][0]["dims"], nlohmann::json({16, 12, 4}));
    EXPECT_EQ(j["series"][0]["loadable"], true);
    EXPECT_EQ(j["skipped"][0]["file"], (dir_ / "notes.txt").string());
}

// Slice positions as written: jitter at the level of the stored digits is the regular grid it rounds; beyond
// it the series is resampled, and the warning says why and where.
namespace {

// Writes `slices` as s<k>.dcm, in slice order.
void writeNamed(const fs::path& dir, const std::vector<SliceSpec>& slices) {
    for (std::size_t k = 0; k < slices.size(); ++k) {
        trident::test::writeSlice(dir / ("s" + std::to_string(k) + ".dcm"), slices[k], linearField);
    }
}

// The HU the loader must give for pixel (x, y) of a slice: its stored value, rescaled.
double storedHu(const SliceSpec& s, int x, int y) {
    const auto px = trident::test::slicePixels(s, linearField);
    return static_cast<double>(static_cast<Sint16>(px[static_cast<std::size_t>(y * s.cols + x)])) * s.slope + s.intercept;
}

const std::string* findWarning(const std::vector<std::string>& w, const std::string& what) {
    for (const auto& s : w) {
        if (s.find(what) != std::string::npos) return &s;
    }
    return nullptr;
}

}  // namespace

TEST_F(DicomSeries, FourSignificantDigitsReadAsTheRegularGridTheyRound) {
    // Like the MR series: 20 oblique 256x256 slices exactly 7 mm apart along their normal, but
    // ImagePositionPatient written to 4 significant digits ("-120.3\-130.7\-59.27"): the gaps read 6.99 to
    // 7.01 mm and the origins drift 0.04 mm off the normal line, all within the written digits.
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    auto slices = stack(20, Eigen::Vector3d(-120.3, -131.7, -66.2), 7.0 * rot.col(2), rot);
    for (auto& s : slices) {
        s.rows = s.cols = 256;
        s.row_spacing = s.col_spacing = 0.9375;
        s.position_format = "%.4g";
    }
    writeNamed(dir_, slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    ASSERT_TRUE(info.refusal.empty()) << info.refusal;
    EXPECT_FALSE(info.resampled) << ::testing::PrintToString(info.warnings);
    EXPECT_EQ(info.dims, Eigen::Vector3i(256, 256, 20));
    EXPECT_GT(info.max_slice_gap_mm - info.min_slice_gap_mm, 0.01);  // the gaps as written do vary
    EXPECT_GT(info.grid_departure_in_plane_mm, 0.01);                // beyond the former fixed 0.01 mm
    EXPECT_LE(info.grid_departure_normal_mm, info.grid_tolerance_normal_mm);
    EXPECT_LE(info.grid_departure_in_plane_mm, info.grid_tolerance_in_plane_mm);
    // Half a unit in the last digit: 0.05 mm for "-130.7", 0.005 mm for "-59.27"; along the normal
    // (0, -0.139, 0.990) and the column (0, 0.990, 0.139) direction.
    EXPECT_NEAR(info.grid_tolerance_normal_mm, 0.05 * std::sin(8 * M_PI / 180) + 0.005 * std::cos(8 * M_PI / 180), 1e-3);
    EXPECT_NEAR(info.grid_tolerance_in_plane_mm, 0.05 * std::cos(8 * M_PI / 180) + 0.005 * std::sin(8 * M_PI / 180), 1e-3);
    const std::string* note = findWarning(info.warnings, "regular grid within their stored precision");
    ASSERT_NE(note, nullptr) << ::testing::PrintToString(info.warnings);
    EXPECT_NE(note->find("fitted"), std::string::npos) << *note;
    EXPECT_FALSE(hasWarning(info.warnings, "gantry tilt"));

    const auto v = trident::dicom::loadSeries(dir_);
    EXPECT_EQ(v.dims, Eigen::Vector3i(256, 256, 20));
    EXPECT_NEAR(v.spacing.x(), 0.9375, 1e-12);
    EXPECT_NEAR(v.spacing.y(), 0.9375, 1e-12);
    EXPECT_NEAR(v.spacing.z(), 7.0, 2 * info.grid_tolerance_normal_mm / 19);
    EXPECT_TRUE(v.direction.isApprox(rot, 1e-5)) << v.direction;
    EXPECT_LT((v.origin - slices[0].position).norm(), 0.1);
    // Original voxels: every slice's pixels, unchanged.
    for (int k : {0, 7, 19}) {
        for (auto [x, y] : {std::pair{0, 0}, std::pair{255, 0}, std::pair{17, 200}, std::pair{255, 255}}) {
            EXPECT_EQ(at(v, x, y, k), storedHu(slices[static_cast<std::size_t>(k)], x, y)) << k << " " << x << " " << y;
        }
    }
}

TEST_F(DicomSeries, JitterOfOneLastDigitIsRegularTwoIsUneven) {
    // Axial slices 7 mm apart, positions to 4 decimals: each is uncertain by 0.00005 mm (plus float32
    // rounding, 73 mm * 2^-24 = 0.000004 mm). Slice 4 written one last digit high: the regular grid through
    // the others lies within 0.00005 mm of every position. Two digits high: no regular grid does.
    for (const double jitter : {1e-4, 2e-4}) {
        SCOPED_TRACE(jitter);
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        auto slices = stack(10, Eigen::Vector3d(-5, 3, 10), Eigen::Vector3d(0, 0, 7.0));
        for (auto& s : slices) s.position_format = "%.4f";
        slices[4].position.z() += jitter;
        writeNamed(dir_, slices);
        const auto info = trident::dicom::scanFolder(dir_).at(0);
        ASSERT_TRUE(info.refusal.empty()) << info.refusal;
        EXPECT_NEAR(info.grid_tolerance_normal_mm, 0.5e-4 + 73 * std::pow(2.0, -24), 1e-7);
        EXPECT_NEAR(info.grid_departure_normal_mm, jitter / 2, 1e-9);
        if (jitter < 1.5e-4) {
            EXPECT_FALSE(info.resampled) << ::testing::PrintToString(info.warnings);
            EXPECT_FALSE(hasWarning(info.warnings, "uneven"));
            const auto v = trident::dicom::loadSeries(dir_);
            EXPECT_EQ(v.dims, Eigen::Vector3i(16, 12, 10));
            EXPECT_NEAR(v.spacing.z(), 7.0, 1e-4);
            for (int k = 0; k < 10; ++k) EXPECT_EQ(at(v, 5, 6, k), storedHu(slices[static_cast<std::size_t>(k)], 5, 6));
        } else {
            EXPECT_TRUE(info.resampled);
            const std::string* w = findWarning(info.warnings, "uneven slice spacing");
            ASSERT_NE(w, nullptr) << ::testing::PrintToString(info.warnings);
            EXPECT_NE(w->find("farthest s4.dcm"), std::string::npos) << *w;
            EXPECT_NE(w->find("largest between s3.dcm and s4.dcm"), std::string::npos) << *w;
            EXPECT_NE(w->find("beyond the 5.4e-05 mm"), std::string::npos) << *w;
            EXPECT_TRUE(hasWarning(info.warnings, "resampled onto a regular grid (16x12x10, slice spacing 7.000 mm along "
                                                  "the slice normal) for uneven slice spacing 6.9998-7.0002 mm"))
                << ::testing::PrintToString(info.warnings);
        }
    }
}

TEST_F(DicomSeries, OffsetOfOneLastDigitInPlaneIsNoTiltTwoIs) {
    for (const double jitter : {1e-4, 2e-4}) {
        SCOPED_TRACE(jitter);
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        auto slices = stack(10, Eigen::Vector3d(-5, 3, 10), Eigen::Vector3d(0, 0, 7.0));
        for (auto& s : slices) s.position_format = "%.4f";
        slices[6].position.x() += jitter;
        writeNamed(dir_, slices);
        const auto info = trident::dicom::scanFolder(dir_).at(0);
        ASSERT_TRUE(info.refusal.empty()) << info.refusal;
        EXPECT_NEAR(info.grid_departure_in_plane_mm, jitter / 2, 1e-9);
        EXPECT_EQ(info.resampled, jitter > 1.5e-4) << ::testing::PrintToString(info.warnings);
        EXPECT_EQ(hasWarning(info.warnings, "gantry tilt"), jitter > 1.5e-4) << ::testing::PrintToString(info.warnings);
        EXPECT_FALSE(hasWarning(info.warnings, "uneven"));
        if (info.resampled) {
            // Only the in-plane placement is resampled: the grid planes are the slices, 7 mm apart.
            const auto v = trident::dicom::loadSeries(dir_);
            EXPECT_EQ(v.dims.z(), 10);
            EXPECT_NEAR(v.spacing.z(), 7.0, 1e-9);
        }
    }
}

TEST_F(DicomSeries, TrailingZerosDroppedByTheWriterDoNotWidenTheTolerance) {
    // A %g-style writer drops trailing zeros: "2.5" next to "-19.87654321" means 2.500000000, not 2.5 +- 0.05.
    // So "7.54" where 7.5 belongs is 0.04 mm off, far beyond the writer's precision: resampled. Without the
    // x values' digits, the writer's precision is unknown beyond the digits of 7.54 itself.
    auto slices = stack(6, Eigen::Vector3d(-19.87654321, 4.5, 0), Eigen::Vector3d(0, 0, 2.5));
    slices[3].position.z() = 7.54;
    writeNamed(dir_, slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_TRUE(info.resampled) << ::testing::PrintToString(info.warnings);
    EXPECT_LT(info.grid_tolerance_normal_mm, 1e-6);
    EXPECT_TRUE(hasWarning(info.warnings, "farthest s3.dcm")) << ::testing::PrintToString(info.warnings);
}

TEST_F(DicomSeries, MalformedPositionIsRefusedNamingFileAndField) {
    for (const auto& [text, why] : {std::pair<std::string, std::string>{"1.5\\abc\\3", "value 2 of 3 is not a decimal number"},
                                    {"1.5\\2", "has 2 value(s), 3 expected"},
                                    {"1.5\\2\\3.4.5", "value 3 of 3 is not a decimal number"},
                                    {"1.5\\2\\nan", "value 3 of 3 is not a decimal number"}}) {
        SCOPED_TRACE(text);
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        auto slices = stack(3, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 2.0));
        slices[1].position_text = text;
        writeNamed(dir_, slices);
        const auto info = trident::dicom::scanFolder(dir_).at(0);
        EXPECT_NE(info.refusal.find((dir_ / "s1.dcm").string()), std::string::npos) << info.refusal;
        EXPECT_NE(info.refusal.find("ImagePositionPatient (0020,0032) " + why), std::string::npos) << info.refusal;
        try {
            (void)trident::dicom::loadSeries(dir_);
            FAIL() << "loaded a series with ImagePositionPatient " << text;
        } catch (const trident::ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find("s1.dcm: ImagePositionPatient"), std::string::npos) << e.what();
        }
    }
}

TEST_F(DicomSeries, SlicesNotParallelWithinTheirDigitsAreReported) {
    // One slice turned by 0.03 deg: the same orientation group (IOP within 1e-3), but 10 digits say it is
    // turned; the volume keeps the first slice's orientation and the warning says how far that moves pixels.
    auto slices = stack(4, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 2.0));
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(5e-4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    slices[2].row = turn * slices[2].row;
    slices[2].col = turn * slices[2].col;
    writeNamed(dir_, slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    ASSERT_TRUE(info.refusal.empty()) << info.refusal;
    const std::string* w = findWarning(info.warnings, "slices not parallel within their stored precision");
    ASSERT_NE(w, nullptr) << ::testing::PrintToString(info.warnings);
    EXPECT_NE(w->find("of s2.dcm differs from that of s0.dcm by 0.029 deg"), std::string::npos) << *w;
    EXPECT_NE(w->find("by up to 0.0068 mm"), std::string::npos) << *w;  // 5e-4 * |(15 * 0.8, 11 * 0.6)| mm
}

TEST_F(DicomSeries, NoSliceMovesByMoreThanATenthOfAVoxelWithoutResampling) {
    // A 0.2 mm stack written "0", "0.2", "0.4", "1" (one significant digit: "1" may be anything from 0.5 to
    // 1.5), so slice 3 at 0.7 instead of 0.6 would pass as rounding. A tenth of the gap (0.02 mm) is the most
    // the grid may move it.
    auto slices = stack(6, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.2));
    slices[3].position.z() = 0.7;
    writeNamed(dir_, slices);
    const auto info = trident::dicom::scanFolder(dir_).at(0);
    EXPECT_TRUE(info.resampled) << ::testing::PrintToString(info.warnings);
    EXPECT_NEAR(info.grid_tolerance_normal_mm, 0.02, 1e-12);
    EXPECT_NEAR(info.grid_departure_normal_mm, 0.05, 1e-9);
    EXPECT_TRUE(hasWarning(info.warnings, "farthest s3.dcm), beyond the 0.020 mm allowed (a tenth of the median gap; "
                                          "the stored digits alone would allow 0.500 mm)"))
        << ::testing::PrintToString(info.warnings);
}
