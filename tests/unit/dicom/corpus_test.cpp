// Robustness: every file of the pydicom test corpus loads or gives a ConfigError naming the file.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <filesystem>

#include "trident/dicom/series.hpp"
#include "trident/sdk/errors.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = "/usr/lib/python3/dist-packages/pydicom/data/test_files";

std::vector<fs::path> corpusFiles() {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(kCorpus)) {
        if (e.is_regular_file()) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

TEST(DicomCorpus, EveryFileLoadsOrFailsNamingIt) {
    if (!fs::exists(kCorpus)) GTEST_SKIP() << "pydicom test corpus absent (install python3-pydicom): " << kCorpus;
    int loaded = 0, refused = 0;
    for (const auto& file : corpusFiles()) {
        SCOPED_TRACE(file.string());
        try {
            const auto v = trident::dicom::loadSeries(file);
            ASSERT_GT(v.dims.prod(), 0);
            ASSERT_EQ(v.voxels.size(), static_cast<std::size_t>(v.dims.prod()));
            ASSERT_TRUE(v.spacing.allFinite() && (v.spacing.array() > 0).all());
            ASSERT_NEAR(std::abs(v.direction.determinant()), 1.0, 1e-3);
            ++loaded;
        } catch (const trident::ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
            ++refused;
        }
        EXPECT_NO_THROW((void)trident::dicom::scan(file));
    }
    EXPECT_GE(loaded, 5);
    EXPECT_GE(refused, 5);
}

TEST(DicomCorpus, CompressedFilesMatchTheirUncompressedOriginal) {
    if (!fs::exists(kCorpus)) GTEST_SKIP() << "pydicom test corpus absent: " << kCorpus;
    const auto reference = trident::dicom::loadSeries(kCorpus / "MR_small.dcm");
    for (const char* name : {"MR_small_RLE.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_implicit.dcm",
                             "MR_small_bigendian.dcm", "MR_small_expb.dcm"}) {
        SCOPED_TRACE(name);
        const auto v = trident::dicom::loadSeries(kCorpus / name);
        EXPECT_EQ(v.dims, reference.dims);
        EXPECT_TRUE(v.origin.isApprox(reference.origin));
        EXPECT_EQ(v.voxels, reference.voxels);
    }
}

TEST(DicomCorpus, KnownFilesGiveKnownAnswers) {
    if (!fs::exists(kCorpus)) GTEST_SKIP() << "pydicom test corpus absent: " << kCorpus;
    const auto ct = trident::dicom::scan(kCorpus / "CT_small.dcm").series.at(0);
    EXPECT_EQ(ct.modality, "CT");
    EXPECT_EQ(ct.dims, Eigen::Vector3i(128, 128, 1));
    EXPECT_TRUE(ct.refusal.empty()) << ct.refusal;
    try {
        (void)trident::dicom::loadSeries(kCorpus / "JPEG2000.dcm");
        FAIL() << "JPEG 2000 decoded";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("JPEG 2000"), std::string::npos) << e.what();
    }
    try {
        (void)trident::dicom::loadSeries(kCorpus / "MR_truncated.dcm");
        FAIL() << "truncated file loaded";
    } catch (const trident::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("MR_truncated.dcm"), std::string::npos) << e.what();
    }
    // A DICOMDIR: its folder is scanned.
    const auto dicomdir = trident::dicom::scan(kCorpus / "dicomdirtests" / "DICOMDIR");
    EXPECT_FALSE(dicomdir.series.empty());
}
