// CT Image Storage series writer (DCMTK): one uncompressed little-endian explicit file per axial slice.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "trident/phantom/phantom.hpp"
#include "trident/sdk/errors.hpp"
#include "uid.hpp"

namespace trident::phantom {
namespace {

constexpr double kRescaleIntercept = -1024.0;  // stored = HU + 1024, unsigned 16 bit

std::string ds(double x) {  // DICOM decimal string, at most 16 characters
    std::ostringstream s;
    s << std::setprecision(10) << (std::abs(x) < 1e-12 ? 0.0 : x);
    return s.str();
}

std::string ds3(const Eigen::Vector3d& v) { return ds(v.x()) + "\\" + ds(v.y()) + "\\" + ds(v.z()); }

bool validUid(const std::string& uid) {
    if (uid.empty() || uid.size() > 64 || uid.front() == '.' || uid.back() == '.') return false;
    for (std::size_t i = 0; i < uid.size(); ++i) {
        const char c = uid[i];
        if (c == '.') {
            if (uid[i - 1] == '.') return false;
        } else if (c < '0' || c > '9') {
            return false;
        } else if (c == '0' && (i == 0 || uid[i - 1] == '.') && i + 1 < uid.size() && uid[i + 1] != '.') {
            return false;  // no leading zeros in a component
        }
    }
    return true;
}

void put(DcmDataset& d, const DcmTagKey& tag, const std::string& value, const std::filesystem::path& file) {
    const OFCondition c = d.putAndInsertString(tag, value.c_str());
    if (c.bad()) throw std::runtime_error(file.string() + ": cannot set " + DcmTag(tag).getTagName() + ": " + c.text());
}

void validate(const trident::Volume& v, const PhantomTruth& truth) {
    const std::string where = "writeDicomSeries";
    if ((v.dims.array() <= 0).any() || v.dims.x() > 65535 || v.dims.y() > 65535) {
        throw ConfigError(where + ": dims", "expected 1 .. 65535 voxels per axis");
    }
    if (v.voxels.size() != static_cast<std::size_t>(v.dims.prod())) {
        throw ConfigError(where + ": voxels", "expected " + std::to_string(v.dims.prod()) + " voxels, got " +
                                                  std::to_string(v.voxels.size()));
    }
    if (!(v.spacing.array() > 0).all() || !v.spacing.allFinite()) {
        throw ConfigError(where + ": spacing", "expected positive finite spacing");
    }
    if (!v.origin.allFinite() || !(v.direction.transpose() * v.direction).isIdentity(1e-6) ||
        v.direction.determinant() <= 0) {
        throw ConfigError(where + ": direction", "expected a finite origin and a right-handed orthonormal direction");
    }
    for (const auto& [name, uid] : {std::pair{"series_uid", truth.series_uid}, std::pair{"study_uid", truth.study_uid},
                                    std::pair{"frame_of_reference_uid", truth.frame_of_reference_uid}}) {
        if (!validUid(uid)) throw ConfigError(where + ": " + name, "not a valid DICOM UID: \"" + uid + "\"");
    }
    for (std::size_t i = 0; i < v.voxels.size(); ++i) {
        if (v.voxels[i] < kRescaleIntercept) {
            throw ConfigError(where + ": voxels", "voxel " + std::to_string(i) + " is " + std::to_string(v.voxels[i]) +
                                                      " HU, below the storable minimum of -1024");
        }
    }
}

}  // namespace

void writeDicomSeries(const trident::Volume& volume, const PhantomTruth& truth, const std::filesystem::path& dir) {
    validate(volume, truth);
    std::filesystem::create_directories(dir);
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.is_regular_file() && entry.path().extension() == ".dcm") std::filesystem::remove(entry.path());
    }
    const int nx = volume.dims.x(), ny = volume.dims.y(), nz = volume.dims.z();
    const Eigen::Vector3d row = volume.direction.col(0), col = volume.direction.col(1), normal = volume.direction.col(2);
    const std::string orientation = ds3(row) + "\\" + ds3(col);
    std::vector<Uint16> pixels(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
    for (int k = 0; k < nz; ++k) {
        std::ostringstream name;
        name << "CT_" << std::setw(4) << std::setfill('0') << (k + 1) << ".dcm";
        const std::filesystem::path file = dir / name.str();
        const Eigen::Vector3d position = volume.origin + normal * (volume.spacing.z() * k);
        DcmFileFormat format;
        DcmDataset& d = *format.getDataset();
        const auto set = [&](const DcmTagKey& tag, const std::string& value) { put(d, tag, value, file); };
        set(DCM_SOPClassUID, UID_CTImageStorage);
        set(DCM_SOPInstanceUID, detail::derivedUid(truth.series_uid + "/instance/" + std::to_string(k)));
        // Patient, study, series, frame of reference, equipment.
        set(DCM_PatientName, "Trident^Phantom");
        set(DCM_PatientID, "TRIDENT-PHANTOM");
        set(DCM_PatientBirthDate, "");
        set(DCM_PatientSex, "O");
        set(DCM_StudyInstanceUID, truth.study_uid);
        set(DCM_StudyDate, "20220301");
        set(DCM_StudyTime, "120000");
        set(DCM_ReferringPhysicianName, "");
        set(DCM_StudyID, "1");
        set(DCM_AccessionNumber, "");
        set(DCM_StudyDescription, "Synthetic CBCT jaw phantom");
        set(DCM_Modality, "CT");
        set(DCM_SeriesInstanceUID, truth.series_uid);
        set(DCM_SeriesNumber, "1");
        set(DCM_SeriesDescription, "Jaw phantom, tooth 46 missing, U-type locating tube");
        set(DCM_PatientPosition, "HFS");
        set(DCM_FrameOfReferenceUID, truth.frame_of_reference_uid);
        set(DCM_PositionReferenceIndicator, "");
        set(DCM_Manufacturer, "Trident phantom");
        set(DCM_ManufacturerModelName, "trident_phantom");
        // General and CT image, image plane, pixel.
        set(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
        set(DCM_InstanceNumber, std::to_string(k + 1));
        set(DCM_AcquisitionNumber, "1");
        set(DCM_ContentDate, "20220301");
        set(DCM_ContentTime, "120000");
        set(DCM_KVP, "90");
        set(DCM_ImagePositionPatient, ds3(position));
        set(DCM_ImageOrientationPatient, orientation);
        set(DCM_SliceLocation, ds(position.dot(normal)));
        set(DCM_SliceThickness, ds(volume.spacing.z()));
        set(DCM_SpacingBetweenSlices, ds(volume.spacing.z()));
        set(DCM_PixelSpacing, ds(volume.spacing.y()) + "\\" + ds(volume.spacing.x()));  // row \ column spacing
        set(DCM_PhotometricInterpretation, "MONOCHROME2");
        set(DCM_RescaleIntercept, ds(kRescaleIntercept));
        set(DCM_RescaleSlope, "1");
        set(DCM_RescaleType, "HU");
        set(DCM_WindowCenter, "400");
        set(DCM_WindowWidth, "3000");
        OFCondition c = d.putAndInsertUint16(DCM_SamplesPerPixel, 1);
        if (c.good()) c = d.putAndInsertUint16(DCM_Rows, static_cast<Uint16>(ny));
        if (c.good()) c = d.putAndInsertUint16(DCM_Columns, static_cast<Uint16>(nx));
        if (c.good()) c = d.putAndInsertUint16(DCM_BitsAllocated, 16);
        if (c.good()) c = d.putAndInsertUint16(DCM_BitsStored, 16);
        if (c.good()) c = d.putAndInsertUint16(DCM_HighBit, 15);
        if (c.good()) c = d.putAndInsertUint16(DCM_PixelRepresentation, 0);
        const std::size_t offset = pixels.size() * static_cast<std::size_t>(k);
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            pixels[i] = static_cast<Uint16>(volume.voxels[offset + i] - static_cast<int>(kRescaleIntercept));
        }
        if (c.good()) c = d.putAndInsertUint16Array(DCM_PixelData, pixels.data(), static_cast<unsigned long>(pixels.size()));
        if (c.good()) c = format.saveFile(file.c_str(), EXS_LittleEndianExplicit);
        if (c.bad()) throw std::runtime_error(file.string() + ": cannot write DICOM slice: " + c.text());
    }
}

}  // namespace trident::phantom
