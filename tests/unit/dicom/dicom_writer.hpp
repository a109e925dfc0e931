#pragma once
// Writes small CT series with DCMTK for the loader tests: known geometry and an analytic HU field.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace trident::test {

// HU as a function of the LPS position (mm).
using Field = std::function<double(const Eigen::Vector3d&)>;

inline double linearField(const Eigen::Vector3d& x) { return 3.0 * x.x() - 2.0 * x.y() + 5.0 * x.z() + 100.0; }

struct SliceSpec {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d row = Eigen::Vector3d::UnitX(), col = Eigen::Vector3d::UnitY();
    int rows = 12, cols = 16;
    double row_spacing = 0.6, col_spacing = 0.8;  // PixelSpacing [between rows, between columns]
    int instance = 1;
    double slope = 1.0, intercept = -1024.0;
    std::string series_uid = "1.2.826.0.1.3680043.2.1125.99.1";
    std::string study_uid = "1.2.826.0.1.3680043.2.1125.99.0";
    double thickness = 1.0;
    // How ImagePositionPatient is written: a printf format for each value, or, if `position_text` is set,
    // that text as is (for malformed values).
    std::string position_format = "%.10g";
    std::string position_text;
};

inline std::string fmtNumbers(std::initializer_list<double> v, const char* format = "%.10g") {
    std::string s;
    char b[64];
    for (double x : v) {
        std::snprintf(b, sizeof b, format, x);
        s += (s.empty() ? "" : "\\") + std::string(b);
    }
    return s;
}

// Stored (signed 16-bit) pixels of a slice sampling `field` at its pixel centres.
inline std::vector<Uint16> slicePixels(const SliceSpec& s, const Field& field) {
    std::vector<Uint16> px(static_cast<std::size_t>(s.rows * s.cols));
    for (int y = 0; y < s.rows; ++y) {
        for (int x = 0; x < s.cols; ++x) {
            const Eigen::Vector3d p = s.position + x * s.col_spacing * s.row + y * s.row_spacing * s.col;
            const double stored = std::round((field(p) - s.intercept) / s.slope);
            px[static_cast<std::size_t>(y * s.cols + x)] = static_cast<Uint16>(static_cast<Sint16>(stored));
        }
    }
    return px;
}

inline void putCommon(DcmDataset* ds, const SliceSpec& s, const char* sop_class) {
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, sop_class);
    ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT));
    ds->putAndInsertString(DCM_StudyInstanceUID, s.study_uid.c_str());
    ds->putAndInsertString(DCM_SeriesInstanceUID, s.series_uid.c_str());
    ds->putAndInsertString(DCM_FrameOfReferenceUID, "1.2.826.0.1.3680043.2.1125.99.2");
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertString(DCM_Manufacturer, "Trident test");
    ds->putAndInsertString(DCM_SeriesDescription, "synthetic");
    ds->putAndInsertString(DCM_InstanceNumber, std::to_string(s.instance).c_str());
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(s.rows));
    ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(s.cols));
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
}

// One CT Image Storage file per slice.
inline void writeSlice(const std::filesystem::path& file, const SliceSpec& s, const Field& field,
                       E_TransferSyntax xfer = EXS_LittleEndianExplicit) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    putCommon(ds, s, UID_CTImageStorage);
    const std::string ipp = !s.position_text.empty()
                                ? s.position_text
                                : fmtNumbers({s.position.x(), s.position.y(), s.position.z()}, s.position_format.c_str());
    ds->putAndInsertString(DCM_ImagePositionPatient, ipp.c_str());
    ds->putAndInsertString(DCM_ImageOrientationPatient,
                           fmtNumbers({s.row.x(), s.row.y(), s.row.z(), s.col.x(), s.col.y(), s.col.z()}).c_str());
    ds->putAndInsertString(DCM_PixelSpacing, fmtNumbers({s.row_spacing, s.col_spacing}).c_str());
    ds->putAndInsertString(DCM_SliceThickness, fmtNumbers({s.thickness}).c_str());
    ds->putAndInsertString(DCM_RescaleSlope, fmtNumbers({s.slope}).c_str());
    ds->putAndInsertString(DCM_RescaleIntercept, fmtNumbers({s.intercept}).c_str());
    const auto px = slicePixels(s, field);
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    if (xfer != EXS_LittleEndianExplicit) {
        if (ds->chooseRepresentation(xfer, nullptr).bad() || !ds->canWriteXfer(xfer)) {
            throw std::runtime_error("test writer: cannot encode " + file.string());
        }
    }
    if (ff.saveFile(OFFilename(file.c_str()), xfer).bad()) throw std::runtime_error("test writer: cannot write " + file.string());
}

// One Enhanced CT Image Storage file holding all the slices as frames (shared orientation and pixel
// measures; per-frame position and rescale).
inline void writeEnhanced(const std::filesystem::path& file, const std::vector<SliceSpec>& slices, const Field& field) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    const SliceSpec& s0 = slices.front();
    putCommon(ds, s0, UID_EnhancedCTImageStorage);
    ds->putAndInsertString(DCM_NumberOfFrames, std::to_string(slices.size()).c_str());
    DcmItem* shared = nullptr;
    ds->findOrCreateSequenceItem(DCM_SharedFunctionalGroupsSequence, shared, 0);
    DcmItem* item = nullptr;
    shared->findOrCreateSequenceItem(DCM_PlaneOrientationSequence, item, 0);
    item->putAndInsertString(DCM_ImageOrientationPatient,
                             fmtNumbers({s0.row.x(), s0.row.y(), s0.row.z(), s0.col.x(), s0.col.y(), s0.col.z()}).c_str());
    shared->findOrCreateSequenceItem(DCM_PixelMeasuresSequence, item, 0);
    item->putAndInsertString(DCM_PixelSpacing, fmtNumbers({s0.row_spacing, s0.col_spacing}).c_str());
    item->putAndInsertString(DCM_SliceThickness, fmtNumbers({s0.thickness}).c_str());
    std::vector<Uint16> all;
    for (std::size_t k = 0; k < slices.size(); ++k) {
        const SliceSpec& s = slices[k];
        DcmItem* pf = nullptr;
        ds->findOrCreateSequenceItem(DCM_PerFrameFunctionalGroupsSequence, pf, static_cast<signed long>(k));
        pf->findOrCreateSequenceItem(DCM_PlanePositionSequence, item, 0);
        item->putAndInsertString(DCM_ImagePositionPatient, fmtNumbers({s.position.x(), s.position.y(), s.position.z()}).c_str());
        pf->findOrCreateSequenceItem(DCM_PixelValueTransformationSequence, item, 0);
        item->putAndInsertString(DCM_RescaleSlope, fmtNumbers({s.slope}).c_str());
        item->putAndInsertString(DCM_RescaleIntercept, fmtNumbers({s.intercept}).c_str());
        const auto px = slicePixels(s, field);
        all.insert(all.end(), px.begin(), px.end());
    }
    ds->putAndInsertUint16Array(DCM_PixelData, all.data(), static_cast<unsigned long>(all.size()));
    if (ff.saveFile(OFFilename(file.c_str()), EXS_LittleEndianExplicit).bad()) {
        throw std::runtime_error("test writer: cannot write " + file.string());
    }
}

}  // namespace trident::test
