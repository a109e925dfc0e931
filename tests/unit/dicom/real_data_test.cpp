// Real data: a GE head CT with gantry tilt and uneven slice spacing (shared/data/ct-head-gantry-tilt).
// The expected geometry is computed here from the files' own tags, read directly with DCMTK.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "trident/dicom/series.hpp"

namespace fs = std::filesystem;

namespace {

struct TagSlice {
    Eigen::Vector3d ipp, row, col;
    double ps_row = 0, ps_col = 0, slope = 1, intercept = 0, tilt_tag = 0;
    int rows = 0, cols = 0;
    std::vector<double> hu;  // rescaled pixels
};

TagSlice readTags(const fs::path& file) {
    DcmFileFormat ff;
    EXPECT_TRUE(ff.loadFile(OFFilename(file.c_str())).good()) << file;
    DcmDataset* ds = ff.getDataset();
    TagSlice t;
    double v[6];
    for (int i = 0; i < 3; ++i) ds->findAndGetFloat64(DCM_ImagePositionPatient, v[i], static_cast<unsigned long>(i));
    t.ipp = Eigen::Vector3d(v[0], v[1], v[2]);
    for (int i = 0; i < 6; ++i) ds->findAndGetFloat64(DCM_ImageOrientationPatient, v[i], static_cast<unsigned long>(i));
    t.row = Eigen::Vector3d(v[0], v[1], v[2]);
    t.col = Eigen::Vector3d(v[3], v[4], v[5]);
    ds->findAndGetFloat64(DCM_PixelSpacing, t.ps_row, 0);
    ds->findAndGetFloat64(DCM_PixelSpacing, t.ps_col, 1);
    ds->findAndGetFloat64(DCM_RescaleSlope, t.slope);
    ds->findAndGetFloat64(DCM_RescaleIntercept, t.intercept);
    ds->findAndGetFloat64(DCM_GantryDetectorTilt, t.tilt_tag);
    Uint16 r = 0, c = 0, pr = 0;
    ds->findAndGetUint16(DCM_Rows, r);
    ds->findAndGetUint16(DCM_Columns, c);
    ds->findAndGetUint16(DCM_PixelRepresentation, pr);
    t.rows = r;
    t.cols = c;
    const Uint16* px = nullptr;
    unsigned long n = 0;
    ds->findAndGetUint16Array(DCM_PixelData, px, &n);
    t.hu.resize(n);
    for (unsigned long i = 0; i < n; ++i) {
        const double stored = pr ? static_cast<double>(static_cast<Sint16>(px[i])) : static_cast<double>(px[i]);
        t.hu[i] = t.slope * stored + t.intercept;
    }
    return t;
}

// Trilinear sample of the volume at continuous index (i, j, k); NaN outside.
double sampleVolume(const trident::Volume& v, const Eigen::Vector3d& ijk) {
    const Eigen::Vector3d lo = (ijk.array() + 1e-6).floor();  // an index on a grid plane is on it
    if ((lo.array() < 0).any() || lo.x() >= v.dims.x() - 1 || lo.y() >= v.dims.y() - 1 || lo.z() > v.dims.z() - 1) {
        return std::nan("");
    }
    const Eigen::Vector3d f = (ijk - lo).cwiseMax(0.0);
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
        const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
        const int k = std::min(static_cast<int>(lo.z()) + dz, v.dims.z() - 1);
        const double w = (dx ? f.x() : 1 - f.x()) * (dy ? f.y() : 1 - f.y()) * (dz ? f.z() : 1 - f.z());
        const auto idx = (static_cast<std::size_t>(k) * v.dims.y() + static_cast<std::size_t>(lo.y()) + dy) * v.dims.x() +
                         static_cast<std::size_t>(lo.x()) + dx;
        sum += w * v.voxels[idx];
    }
    return sum;
}

}  // namespace

TEST(DicomRealData, GantryTiltHeadCt) {
    const fs::path dir = fs::path(TRIDENT_DATA_DIR) / "ct-head-gantry-tilt";
    if (!fs::exists(dir)) GTEST_SKIP() << "real data absent: " << dir;
    std::vector<TagSlice> tags;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() == ".dcm") tags.push_back(readTags(e.path()));
    }
    ASSERT_EQ(tags.size(), 28u);
    // Expected from the tags: the normal, the sort order, the gaps along it and the shear angle.
    const Eigen::Vector3d n = tags[0].row.cross(tags[0].col).normalized();
    std::sort(tags.begin(), tags.end(), [&](const TagSlice& a, const TagSlice& b) { return a.ipp.dot(n) < b.ipp.dot(n); });
    double min_gap = 1e9, max_gap = 0;
    for (std::size_t k = 0; k + 1 < tags.size(); ++k) {
        const double g = (tags[k + 1].ipp - tags[k].ipp).dot(n);
        min_gap = std::min(min_gap, g);
        max_gap = std::max(max_gap, g);
    }
    const Eigen::Vector3d axis = tags.back().ipp - tags.front().ipp;
    const double tilt = std::acos(axis.normalized().dot(n)) * 180.0 / M_PI;
    EXPECT_NEAR(tilt, tags[0].tilt_tag, 0.05);  // the shear matches the scanner's GantryDetectorTilt

    const auto series = trident::dicom::scanFolder(dir);
    ASSERT_EQ(series.size(), 1u);
    const auto& s = series[0];
    EXPECT_TRUE(s.refusal.empty()) << s.refusal;
    EXPECT_EQ(s.slices, 28);
    EXPECT_EQ(s.manufacturer, "GE MEDICAL SYSTEMS");
    EXPECT_NEAR(s.gantry_tilt_deg, tilt, 1e-6);
    EXPECT_NEAR(s.min_slice_gap_mm, min_gap, 1e-6);
    EXPECT_NEAR(s.max_slice_gap_mm, max_gap, 1e-6);
    EXPECT_NEAR(s.min_slice_gap_mm, 1.08, 0.01);
    EXPECT_NEAR(s.max_slice_gap_mm, 6.99, 0.01);
    EXPECT_TRUE(s.resampled);
    // Real tilt and real unevenness, far beyond what the stored digits allow: resampled, and the warnings
    // say which and where.
    EXPECT_GT(s.grid_departure_in_plane_mm, 1000 * s.grid_tolerance_in_plane_mm);
    EXPECT_GT(s.grid_departure_normal_mm, 1000 * s.grid_tolerance_normal_mm);
    const auto warned = [&](const std::string& what) {
        return std::any_of(s.warnings.begin(), s.warnings.end(), [&](const std::string& w) { return w.find(what) != std::string::npos; });
    };
    EXPECT_TRUE(warned("gantry tilt: the slice stack is sheared by 18.50 deg")) << ::testing::PrintToString(s.warnings);
    EXPECT_TRUE(warned("uneven slice spacing: gaps 1.08 to 7.00 mm")) << ::testing::PrintToString(s.warnings);
    EXPECT_TRUE(warned("for gantry tilt 18.50 deg (shear removed) and uneven slice spacing 1.08-7.00 mm"))
        << ::testing::PrintToString(s.warnings);
    double lo = 1e9, hi = -1e9;
    for (const auto& t : tags) {
        lo = std::min(lo, *std::min_element(t.hu.begin(), t.hu.end()));
        hi = std::max(hi, *std::max_element(t.hu.begin(), t.hu.end()));
    }
    EXPECT_DOUBLE_EQ(s.hu_min, lo);
    EXPECT_DOUBLE_EQ(s.hu_max, hi);

    const auto v = trident::dicom::loadSeries(dir);
    EXPECT_TRUE(v.direction.col(0).isApprox(tags[0].row, 1e-6));
    EXPECT_TRUE(v.direction.col(1).isApprox(tags[0].col, 1e-6));
    EXPECT_TRUE(v.direction.col(2).isApprox(n, 1e-6));
    EXPECT_NEAR(v.spacing.x(), tags[0].ps_col, 1e-9);
    EXPECT_NEAR(v.spacing.y(), tags[0].ps_row, 1e-9);
    EXPECT_NEAR((v.dims.z() - 1) * v.spacing.z(), axis.dot(n), 1e-6);
    ASSERT_EQ(v.voxels.size(), static_cast<std::size_t>(v.dims.prod()));

    // Each acquired pixel, mapped into the volume by its own LPS position, finds its value there.
    const Eigen::Matrix3d to_index = (v.direction * v.spacing.asDiagonal()).inverse();
    for (const std::size_t which : {std::size_t{0}, tags.size() / 2, tags.size() - 1}) {
        SCOPED_TRACE("slice " + std::to_string(which));
        const auto& t = tags[which];
        double err = 0, err_unsheared = 0;
        int count = 0;
        for (int y = 128; y < 384; y += 8) {
            for (int x = 128; x < 384; x += 8) {
                const Eigen::Vector3d p = t.ipp + x * t.ps_col * t.row + y * t.ps_row * t.col;
                const double truth = t.hu[static_cast<std::size_t>(y * t.cols + x)];
                const double got = sampleVolume(v, to_index * (p - v.origin));
                // The same pixel placed as if the stack were not sheared (on the first slice's normal line).
                const Eigen::Vector3d q = tags[0].ipp + n * (t.ipp - tags[0].ipp).dot(n) + x * t.ps_col * t.row +
                                          y * t.ps_row * t.col;
                const double wrong = sampleVolume(v, to_index * (q - v.origin));
                ASSERT_FALSE(std::isnan(got));
                if (std::isnan(wrong)) continue;
                err += std::abs(got - truth);
                err_unsheared += std::abs(wrong - truth);
                ++count;
            }
        }
        ASSERT_GT(count, 100);
        std::printf("slice %zu: mean |volume - pixel| %.2f HU; placed without the shear %.2f HU (%d pixels)\n", which,
                    err / count, err_unsheared / count, count);
        err /= count;
        err_unsheared /= count;
        if (which == 0) {
            EXPECT_LT(err, 0.01);  // the first slice lies on the grid
        } else {
            EXPECT_LT(err, 0.5 * err_unsheared) << err << " vs " << err_unsheared;
        }
        EXPECT_LT(err, 40.0);  // interpolation between slices at most
    }
}

// Real series of the pydicom test corpus (python3-pydicom): a regular CT stack keeps its own geometry and
// voxels; the MR stacks there are localizers with one orientation per image, refused rather than forced
// into one grid.
TEST(DicomRealData, PydicomSeriesKeepTheirOwnGeometry) {
    const fs::path corpus = "/usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests";
    if (!fs::exists(corpus)) GTEST_SKIP() << "pydicom test corpus absent (install python3-pydicom): " << corpus;
    const fs::path dir = corpus / "98892001" / "CT5N";
    std::vector<TagSlice> tags;
    for (const auto& e : fs::directory_iterator(dir)) tags.push_back(readTags(e.path()));
    ASSERT_EQ(tags.size(), 5u);
    const Eigen::Vector3d n = tags[0].row.cross(tags[0].col).normalized();
    std::sort(tags.begin(), tags.end(), [&](const TagSlice& a, const TagSlice& b) { return a.ipp.dot(n) < b.ipp.dot(n); });
    const double gap = (tags[1].ipp - tags[0].ipp).dot(n);

    const auto s = trident::dicom::scanFolder(dir).at(0);
    ASSERT_TRUE(s.refusal.empty()) << s.refusal;
    EXPECT_FALSE(s.resampled) << ::testing::PrintToString(s.warnings);
    EXPECT_EQ(s.dims, Eigen::Vector3i(tags[0].cols, tags[0].rows, 5));
    EXPECT_LE(s.grid_departure_normal_mm, s.grid_tolerance_normal_mm);
    const auto v = trident::dicom::loadSeries(dir);
    EXPECT_EQ(v.dims, Eigen::Vector3i(tags[0].cols, tags[0].rows, 5));
    EXPECT_NEAR(v.spacing.x(), tags[0].ps_col, 1e-12);
    EXPECT_NEAR(v.spacing.y(), tags[0].ps_row, 1e-12);
    EXPECT_NEAR(v.spacing.z(), gap, 1e-6);
    EXPECT_NEAR(gap, 2.5, 1e-6);
    EXPECT_TRUE(v.origin.isApprox(tags[0].ipp, 1e-9)) << v.origin.transpose();
    for (std::size_t k = 0; k < tags.size(); ++k) {
        for (std::size_t i = 0; i < tags[k].hu.size(); ++i) {
            ASSERT_EQ(v.voxels[k * tags[k].hu.size() + i], std::lround(tags[k].hu[i])) << k << " " << i;
        }
    }

    const auto mr = trident::dicom::scanFolder(corpus / "98892003" / "MR700").at(0);
    EXPECT_EQ(mr.modality, "MR");
    EXPECT_NE(mr.refusal.find("mixed orientations in one series (7 different ImageOrientationPatient)"), std::string::npos)
        << mr.refusal;
}
