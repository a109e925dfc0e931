// The DICOM CT series read back with DCMTK: tags, geometry and pixels.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>

#include "../test_files.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"

namespace {

using namespace trident::phantom;

std::string tag(DcmItem& d, const DcmTagKey& key, long pos = -1) {
    OFString v;
    const OFCondition c = pos < 0 ? d.findAndGetOFStringArray(key, v) : d.findAndGetOFString(key, v, pos);
    return c.good() ? std::string(v.c_str()) : std::string("<missing>");
}

double number(DcmItem& d, const DcmTagKey& key, unsigned long pos) {
    Float64 v = 0;
    EXPECT_TRUE(d.findAndGetFloat64(key, v, pos).good()) << DcmTag(key).getTagName();
    return v;
}

std::vector<std::filesystem::path> slices(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> out;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() == ".dcm") out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string bytes(const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool isUid(const std::string& s) {
    return !s.empty() && s.size() <= 64 && s.find_first_not_of("0123456789.") == std::string::npos;
}

TEST(PhantomDicom, SeriesReadsBackWithItsTagsGeometryAndPixels) {
    const auto p = generateJawPhantom({.seed = 5, .voxel_mm = 1.0, .noise_hu = 20});
    const trident::test::TempDir dir;
    writePhantom(p, dir.path());
    ASSERT_TRUE(std::filesystem::exists(dir.path() / "truth.json"));
    const auto files = slices(dir.path() / "dicom");
    const auto& v = p.volume;
    ASSERT_EQ(static_cast<int>(files.size()), v.dims.z());
    std::set<std::string> instance_uids;
    for (std::size_t k = 0; k < files.size(); ++k) {
        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(files[k].c_str()).good()) << files[k];
        DcmDataset& d = *ff.getDataset();
        EXPECT_EQ(tag(d, DCM_SOPClassUID), UID_CTImageStorage);
        EXPECT_EQ(tag(*ff.getMetaInfo(), DCM_MediaStorageSOPClassUID), UID_CTImageStorage);
        EXPECT_EQ(tag(*ff.getMetaInfo(), DCM_TransferSyntaxUID), UID_LittleEndianExplicitTransferSyntax);
        EXPECT_EQ(tag(d, DCM_Modality), "CT");
        EXPECT_EQ(tag(d, DCM_Manufacturer), "Trident phantom");
        EXPECT_EQ(tag(d, DCM_SeriesInstanceUID), p.truth.series_uid);
        EXPECT_EQ(tag(d, DCM_StudyInstanceUID), p.truth.study_uid);
        EXPECT_EQ(tag(d, DCM_FrameOfReferenceUID), p.truth.frame_of_reference_uid);
        EXPECT_FALSE(tag(d, DCM_PatientID).empty());
        const std::string sop = tag(d, DCM_SOPInstanceUID);
        EXPECT_TRUE(isUid(sop)) << sop;
        EXPECT_EQ(tag(*ff.getMetaInfo(), DCM_MediaStorageSOPInstanceUID), sop);
        instance_uids.insert(sop);
        EXPECT_EQ(tag(d, DCM_InstanceNumber), std::to_string(k + 1));
        const Eigen::Vector3d position = v.origin + Eigen::Vector3d(0, 0, v.spacing.z() * double(k));
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(number(d, DCM_ImagePositionPatient, a), position[a], 1e-6);
        const double iop[6] = {1, 0, 0, 0, 1, 0};
        for (int a = 0; a < 6; ++a) EXPECT_NEAR(number(d, DCM_ImageOrientationPatient, a), iop[a], 1e-9);
        EXPECT_NEAR(number(d, DCM_PixelSpacing, 0), v.spacing.y(), 1e-9);
        EXPECT_NEAR(number(d, DCM_PixelSpacing, 1), v.spacing.x(), 1e-9);
        EXPECT_NEAR(number(d, DCM_SliceThickness, 0), v.spacing.z(), 1e-9);
        EXPECT_NEAR(number(d, DCM_RescaleSlope, 0), 1.0, 0);
        EXPECT_NEAR(number(d, DCM_RescaleIntercept, 0), -1024.0, 0);
        Uint16 rows = 0, cols = 0, repr = 9, bits = 0;
        d.findAndGetUint16(DCM_Rows, rows);
        d.findAndGetUint16(DCM_Columns, cols);
        d.findAndGetUint16(DCM_PixelRepresentation, repr);
        d.findAndGetUint16(DCM_BitsAllocated, bits);
        EXPECT_EQ(rows, v.dims.y());
        EXPECT_EQ(cols, v.dims.x());
        EXPECT_EQ(repr, 0);
        EXPECT_EQ(bits, 16);
        const Uint16* px = nullptr;
        unsigned long count = 0;
        ASSERT_TRUE(d.findAndGetUint16Array(DCM_PixelData, px, &count).good());
        ASSERT_EQ(count, static_cast<unsigned long>(rows) * cols);
        const std::size_t offset = count * k;
        std::size_t mismatched = 0;
        for (unsigned long i = 0; i < count; ++i) mismatched += (px[i] - 1024) != v.voxels[offset + i];
        EXPECT_EQ(mismatched, 0u) << "slice " << k;
    }
    EXPECT_EQ(instance_uids.size(), files.size());
}

TEST(PhantomDicom, FilesAreReproducibleAndStaleSlicesAreReplaced) {
    const trident::test::TempDir dir;
    const auto p = generateJawPhantom({.seed = 9, .voxel_mm = 1.5, .noise_hu = 20});
    writeDicomSeries(p.volume, p.truth, dir.path() / "a");
    writeDicomSeries(p.volume, p.truth, dir.path() / "b");
    const auto a = slices(dir.path() / "a"), b = slices(dir.path() / "b");
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(bytes(a[i]), bytes(b[i])) << a[i].filename();
    // A coarser series written over it leaves only its own slices.
    const auto q = generateJawPhantom({.seed = 9, .voxel_mm = 2.0, .noise_hu = 20});
    writeDicomSeries(q.volume, q.truth, dir.path() / "a");
    EXPECT_EQ(static_cast<int>(slices(dir.path() / "a").size()), q.volume.dims.z());
    EXPECT_NE(q.truth.series_uid, p.truth.series_uid);
}

TEST(PhantomDicom, UnwritableVolumesAreRefused) {
    const trident::test::TempDir dir;
    auto p = generateJawPhantom({.seed = 1, .voxel_mm = 2.0, .noise_hu = 0});
    auto bad = p.volume;
    bad.voxels.pop_back();
    EXPECT_THROW(writeDicomSeries(bad, p.truth, dir.path()), trident::ConfigError);
    bad = p.volume;
    bad.voxels[3] = -2000;
    EXPECT_THROW(writeDicomSeries(bad, p.truth, dir.path()), trident::ConfigError);
    auto truth = p.truth;
    truth.series_uid = "1.2.03";
    EXPECT_THROW(writeDicomSeries(p.volume, truth, dir.path()), trident::ConfigError);
    EXPECT_TRUE(slices(dir.path()).empty());
}

}  // namespace
