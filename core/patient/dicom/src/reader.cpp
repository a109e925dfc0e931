// DICOM file headers and pixel decoding with DCMTK (JPEG, JPEG-LS and RLE decoders registered once).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcdatset.h>
#include <dcmtk/dcmdata/dcsequen.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/dcmdata/dccodec.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>
#include <dcmtk/oflog/oflog.h>

#include <algorithm>
#include <Eigen/Geometry>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "internal.hpp"
#include "trident/sdk/errors.hpp"

// GCC 12 warns falsely on `"literal" + std::string` at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

namespace trident::dicom::detail {
namespace {

static_assert(std::endian::native == std::endian::little, "pixel decoding assumes a little-endian host");

// Registers the decoders on first use and removes them when the library unloads, so that DCMTK's
// codec list does not outlive the process as a leak.
struct DcmtkCodecs {
    DcmtkCodecs() {
        OFLog::configure(OFLogger::FATAL_LOG_LEVEL);  // our errors say what is wrong; no DCMTK chatter
        DJDecoderRegistration::registerCodecs();
        DJLSDecoderRegistration::registerCodecs();
        DcmRLEDecoderRegistration::registerCodecs();
    }
    ~DcmtkCodecs() {
        DcmRLEDecoderRegistration::cleanup();
        DJLSDecoderRegistration::cleanup();
        DJDecoderRegistration::cleanup();
    }
    DcmtkCodecs(const DcmtkCodecs&) = delete;
    DcmtkCodecs& operator=(const DcmtkCodecs&) = delete;
};

void initDcmtk() {
    static const DcmtkCodecs codecs;  // thread-safe one-time construction
}

std::string str(DcmItem* item, const DcmTagKey& tag) {
    OFString s;
    if (item && item->findAndGetOFString(tag, s).good()) return std::string(s.c_str());
    return {};
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    while (!s.empty() && s.front() == ' ') s.erase(s.begin());
    return s;
}

bool numbers(DcmItem* item, const DcmTagKey& tag, double* out, int n) {
    if (!item) return false;
    for (int i = 0; i < n; ++i) {
        Float64 v = 0;
        if (item->findAndGetFloat64(tag, v, static_cast<unsigned long>(i)).bad() || !std::isfinite(v)) return false;
        out[i] = v;
    }
    return true;
}

int integer(DcmItem* item, const DcmTagKey& tag, int fallback) {
    if (!item) return fallback;
    Uint16 u = 0;
    if (item->findAndGetUint16(tag, u).good()) return u;
    Sint32 s = 0;
    if (item->findAndGetSint32(tag, s).good()) return s;
    return fallback;
}

// The first item of sequence `seq` in `item`, or null.
DcmItem* sub(DcmItem* item, const DcmTagKey& seq) {
    DcmItem* s = nullptr;
    if (item && item->findAndGetSequenceItem(seq, s, 0).good()) return s;
    return nullptr;
}

// A functional group macro of a frame: the per-frame one, else the shared one.
DcmItem* group(DcmItem* per_frame, DcmItem* shared, const DcmTagKey& seq) {
    if (DcmItem* s = sub(per_frame, seq)) return s;
    return sub(shared, seq);
}

// Reads the `n` values of decimal-string attribute `tag` (`name` in messages) as written. Returns what is
// wrong ("" if nothing): missing, a wrong count, or a value that is not a decimal number.
std::string readWritten(DcmItem* item, const DcmTagKey& tag, const std::string& name, Written* out, unsigned long n) {
    DcmElement* e = nullptr;
    if (!item || item->findAndGetElement(tag, e).bad() || !e || e->getLength() == 0) return name + " missing";
    OFString all;
    e->getOFStringArray(all);
    const std::string quoted = "'" + std::string(all.c_str()).substr(0, 80) + "'";
    if (e->getVM() != n) {
        return name + " has " + std::to_string(e->getVM()) + " value(s), " + std::to_string(n) + " expected: " + quoted;
    }
    for (unsigned long i = 0; i < n; ++i) {
        OFString v;
        if (e->getOFString(v, i).bad() || !parseDecimal(v.c_str(), out[i])) {
            return name + " value " + std::to_string(i + 1) + " of " + std::to_string(n) +
                   " is not a decimal number: " + quoted;
        }
    }
    return {};
}

// Fills geometry and rescale of `f` from the items that hold them (classic: all the dataset).
void readFrameGeometry(Frame& f, DcmItem* position, DcmItem* orientation, DcmItem* measures) {
    std::string problem = readWritten(position, DCM_ImagePositionPatient, "ImagePositionPatient (0020,0032)", f.ipp.data(), 3);
    if (problem.empty()) {
        problem = readWritten(orientation, DCM_ImageOrientationPatient, "ImageOrientationPatient (0020,0037)", f.iop.data(), 6);
    }
    if (!problem.empty()) {
        f.geometry_problem = problem + ": no patient geometry";
        return;
    }
    double ps[2];
    if (!numbers(measures, DCM_PixelSpacing, ps, 2) || !(ps[0] > 0) || !(ps[1] > 0)) {
        f.geometry_problem = "PixelSpacing (0028,0030) missing or not positive";
        return;
    }
    f.position = Eigen::Vector3d(f.ipp[0].value, f.ipp[1].value, f.ipp[2].value);
    f.row_dir = Eigen::Vector3d(f.iop[0].value, f.iop[1].value, f.iop[2].value);
    f.col_dir = Eigen::Vector3d(f.iop[3].value, f.iop[4].value, f.iop[5].value);
    f.row_spacing = ps[0];
    f.col_spacing = ps[1];
    double t = 0;
    if (numbers(measures, DCM_SliceThickness, &t, 1) && t > 0) f.thickness = t;
    f.has_geometry = true;
}

void readRescale(Frame& f, DcmItem* item) {
    double v = 0;
    if (numbers(item, DCM_RescaleSlope, &v, 1) && v != 0) f.slope = v;
    if (numbers(item, DCM_RescaleIntercept, &v, 1)) f.intercept = v;
}

}  // namespace

bool parseDecimal(const std::string& text, Written& out) {
    const std::size_t first = text.find_first_not_of(' ');
    if (first == std::string::npos) return false;
    const std::string s = text.substr(first, text.find_last_not_of(std::string(" \0", 2)) - first + 1);
    std::size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
    std::string digits;  // the mantissa's digits, without the point
    std::size_t int_digits = 0;
    bool point = false;
    for (; i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || (s[i] == '.' && !point)); ++i) {
        if (s[i] == '.') {
            point = true;
            int_digits = digits.size();
        } else {
            digits += s[i];
        }
    }
    if (!point) int_digits = digits.size();
    if (digits.empty()) return false;
    int exponent = 0;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < s.size() && s[j] == '+') ++j;  // from_chars takes '-' but not '+'
        const auto [end, ec] = std::from_chars(s.data() + j, s.data() + s.size(), exponent);
        if (ec != std::errc() || end != s.data() + s.size() || j == s.size()) return false;
        i = s.size();
    }
    if (i != s.size()) return false;
    const std::size_t start = s[0] == '+' ? 1 : 0;
    double value = 0;
    const auto [end, ec] = std::from_chars(s.data() + start, s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) return false;
    out = Written{};
    out.value = value;
    const int decimals = static_cast<int>(digits.size() - int_digits);
    out.quantum = point ? std::pow(10.0, exponent - decimals) : 0.0;
    const std::size_t lead = digits.find_first_not_of('0');
    if (lead != std::string::npos) {
        out.significant = static_cast<int>(digits.size() - lead);
        out.exponent = static_cast<int>(int_digits) - 1 - static_cast<int>(lead) + exponent;
    }
    return true;
}

bool readHeader(const std::filesystem::path& file, FileHeader& h, std::string& reason) {
    initDcmtk();
    const std::string where = file.string();
    DcmFileFormat ff;
    // Values above 4 KiB (the pixels) stay on disk until needed.
    const OFCondition c = ff.loadFile(OFFilename(file.c_str()), EXS_Unknown, EGL_noChange, 4096);
    if (c.bad()) {
        reason = std::string("not readable as DICOM (") + c.text() + ")";
        return false;
    }
    DcmMetaInfo* meta = ff.getMetaInfo();
    DcmDataset* ds = ff.getDataset();
    const std::string media_class = str(meta, DCM_MediaStorageSOPClassUID);
    if (media_class == UID_MediaStorageDirectoryStorage || ds->tagExists(DCM_DirectoryRecordSequence)) {
        reason = "DICOMDIR (media directory); the files it references are scanned from its folder";
        return false;
    }
    const std::string sop_class = str(ds, DCM_SOPClassUID);
    if (!ds->tagExists(DCM_PixelData)) {
        if (ds->tagExists(DCM_FloatPixelData) || ds->tagExists(DCM_DoubleFloatPixelData)) {
            reason = "float pixel data is not supported";
        } else {
            const char* name = dcmFindNameOfUID(sop_class.c_str(), nullptr);
            reason = "no pixel data (SOP class " + (name ? std::string(name) : sop_class.empty() ? "missing" : sop_class) + ")";
        }
        return false;
    }
    h = FileHeader{};
    h.file = file;
    h.study_uid = trim(str(ds, DCM_StudyInstanceUID));
    h.series_uid = trim(str(ds, DCM_SeriesInstanceUID));
    h.frame_of_reference_uid = trim(str(ds, DCM_FrameOfReferenceUID));
    h.modality = trim(str(ds, DCM_Modality));
    h.manufacturer = trim(str(ds, DCM_Manufacturer));
    h.description = trim(str(ds, DCM_SeriesDescription));
    double tilt = 0;
    if (numbers(ds, DCM_GantryDetectorTilt, &tilt, 1)) h.gantry_tilt_tag = tilt;
    h.lossy = trim(str(ds, DCM_LossyImageCompression)) == "01";

    const E_TransferSyntax xfer = ds->getOriginalXfer();
    const DcmXfer x(xfer);
    h.transfer_syntax = std::string(x.getXferName()) + " (" + x.getXferID() + ")";
    if (x.isEncapsulated() && !DcmCodecList::canChangeCoding(xfer, EXS_LittleEndianExplicit)) {
        h.pixel_problem = "transfer syntax " + h.transfer_syntax +
                          " cannot be decoded (supported: uncompressed, deflated, JPEG, JPEG-LS, RLE)";
    }

    h.rows = integer(ds, DCM_Rows, 0);
    h.cols = integer(ds, DCM_Columns, 0);
    h.bits_allocated = integer(ds, DCM_BitsAllocated, 0);
    h.bits_stored = integer(ds, DCM_BitsStored, h.bits_allocated);
    h.high_bit = integer(ds, DCM_HighBit, h.bits_stored - 1);
    h.pixel_representation = integer(ds, DCM_PixelRepresentation, 0);
    h.samples = integer(ds, DCM_SamplesPerPixel, 1);
    h.frames = integer(ds, DCM_NumberOfFrames, 1);
    const std::string photometric = trim(str(ds, DCM_PhotometricInterpretation));
    if (h.rows <= 0 || h.cols <= 0) {
        h.pixel_problem = "Rows/Columns (0028,0010/0011) missing or zero";
    } else if (h.samples != 1 || (!photometric.empty() && photometric.rfind("MONOCHROME", 0) != 0)) {
        h.pixel_problem = "colour image (SamplesPerPixel " + std::to_string(h.samples) + ", " + photometric +
                          "): only greyscale volumes are loaded";
    } else if (h.bits_allocated != 8 && h.bits_allocated != 16 && h.bits_allocated != 32) {
        h.pixel_problem = "BitsAllocated " + std::to_string(h.bits_allocated) + " is not supported (8, 16 or 32)";
    } else if (h.bits_stored < 1 || h.bits_stored > h.bits_allocated || h.high_bit < h.bits_stored - 1 ||
               h.high_bit >= h.bits_allocated) {
        h.pixel_problem = "inconsistent BitsStored " + std::to_string(h.bits_stored) + " / HighBit " +
                          std::to_string(h.high_bit) + " for BitsAllocated " + std::to_string(h.bits_allocated);
    } else if (h.frames < 1 || h.frames > 100000) {
        h.pixel_problem = "NumberOfFrames " + std::to_string(h.frames) + " is out of range";
    }
    if (h.frames < 1 || h.frames > 100000) h.frames = 1;

    Frame base;
    base.file = file;
    base.rows = h.rows;
    base.cols = h.cols;
    base.instance = integer(ds, DCM_InstanceNumber, 0);

    DcmItem* shared = sub(ds, DCM_SharedFunctionalGroupsSequence);
    DcmSequenceOfItems* per_frame = nullptr;
    if (ds->findAndGetSequence(DCM_PerFrameFunctionalGroupsSequence, per_frame).good() && per_frame) {
        // Enhanced (multi-frame) image: geometry and rescale from the functional groups.
        const int n = static_cast<int>(per_frame->card());
        if (n != h.frames && h.pixel_problem.empty()) {
            h.pixel_problem = "PerFrameFunctionalGroupsSequence has " + std::to_string(n) +
                              " items for NumberOfFrames " + std::to_string(h.frames);
        }
        for (int k = 0; k < std::min(n, h.frames); ++k) {
            DcmItem* pf = per_frame->getItem(static_cast<unsigned long>(k));
            Frame f = base;
            f.frame = k;
            f.instance = base.instance * 100000 + k;
            readFrameGeometry(f, group(pf, shared, DCM_PlanePositionSequence),
                              group(pf, shared, DCM_PlaneOrientationSequence),
                              group(pf, shared, DCM_PixelMeasuresSequence));
            readRescale(f, ds);
            readRescale(f, group(pf, shared, DCM_PixelValueTransformationSequence));
            h.images.push_back(f);
        }
        if (h.images.empty()) {
            Frame f = base;
            f.geometry_problem = "enhanced image without frames";
            h.images.push_back(f);
        }
        return true;
    }

    Frame f = base;
    readFrameGeometry(f, ds, ds, ds);
    readRescale(f, ds);
    if (h.frames == 1) {
        h.images.push_back(f);
        return true;
    }
    // Classic multi-frame: frame k lies at ImagePositionPatient + offset_k along the normal
    // (GridFrameOffsetVector, RT dose); without it there is no per-frame geometry.
    std::vector<Written> offsets(static_cast<std::size_t>(h.frames));
    std::string grid_problem;
    if (!ds->tagExists(DCM_GridFrameOffsetVector)) {
        grid_problem = "multi-frame image (" + std::to_string(h.frames) +
                       " frames) without per-frame positions (no functional groups or GridFrameOffsetVector)";
    } else {
        grid_problem = readWritten(ds, DCM_GridFrameOffsetVector, "GridFrameOffsetVector (3004,000C)", offsets.data(),
                                   static_cast<unsigned long>(h.frames));
        if (!grid_problem.empty()) grid_problem += ": no per-frame positions";
    }
    for (int k = 0; k < h.frames; ++k) {
        Frame g = f;
        g.frame = k;
        g.instance = base.instance * 100000 + k;
        if (!grid_problem.empty()) {
            g.has_geometry = false;
            g.geometry_problem = grid_problem;
        } else if (g.has_geometry) {
            g.grid_offset = offsets[static_cast<std::size_t>(k)];
            g.position = f.position + g.grid_offset.value * f.row_dir.cross(f.col_dir).normalized();
        }
        h.images.push_back(g);
    }
    return true;
}

std::vector<std::vector<std::int16_t>> decodeFrames(const FileHeader& h, std::size_t& clipped) {
    initDcmtk();
    const std::string where = h.file.string();
    if (!h.pixel_problem.empty()) throw ConfigError(where, h.pixel_problem);
    DcmFileFormat ff;
    const OFCondition c = ff.loadFile(OFFilename(h.file.c_str()));
    if (c.bad()) throw ConfigError(where, std::string("not readable as DICOM (") + c.text() + ")");
    DcmDataset* ds = ff.getDataset();
    if (DcmXfer(ds->getOriginalXfer()).isEncapsulated()) {
        if (ds->chooseRepresentation(EXS_LittleEndianExplicit, nullptr).bad() ||
            !ds->canWriteXfer(EXS_LittleEndianExplicit)) {
            throw ConfigError(where, "PixelData: cannot decode transfer syntax " + h.transfer_syntax);
        }
    }
    DcmElement* e = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, e).bad() || !e) throw ConfigError(where, "PixelData missing");
    const std::uint8_t* bytes = nullptr;
    if (e->getVR() == EVR_OW) {
        Uint16* p = nullptr;
        if (e->getUint16Array(p).good()) bytes = reinterpret_cast<const std::uint8_t*>(p);
    } else {
        Uint8* p = nullptr;
        if (e->getUint8Array(p).good()) bytes = p;
    }
    const std::size_t length = e->getLength();
    const std::size_t bpp = static_cast<std::size_t>(h.bits_allocated / 8);
    const std::size_t per_frame = static_cast<std::size_t>(h.rows) * static_cast<std::size_t>(h.cols);
    const std::size_t need = per_frame * bpp * static_cast<std::size_t>(h.frames);
    if (!bytes || length < need) {
        throw ConfigError(where, "PixelData (7FE0,0010) has " + std::to_string(bytes ? length : 0) + " bytes; " +
                                     std::to_string(h.frames) + " frame(s) of " + std::to_string(h.rows) + "x" +
                                     std::to_string(h.cols) + " at " + std::to_string(h.bits_allocated) +
                                     " bits need " + std::to_string(need));
    }
    const int shift = h.high_bit + 1 - h.bits_stored;
    const std::uint32_t mask = h.bits_stored >= 32 ? 0xffffffffu : ((1u << h.bits_stored) - 1u);
    const bool is_signed = h.pixel_representation == 1;
    const std::int64_t sign_bit = std::int64_t{1} << (h.bits_stored - 1);
    std::vector<std::vector<std::int16_t>> out(static_cast<std::size_t>(h.frames));
    for (std::size_t k = 0; k < out.size(); ++k) {
        const Frame& f = h.images[std::min(k, h.images.size() - 1)];
        auto& img = out[k];
        img.resize(per_frame);
        const std::uint8_t* src = bytes + k * per_frame * bpp;
        for (std::size_t p = 0; p < per_frame; ++p) {
            std::uint32_t u = 0;
            if (bpp == 1) {
                u = src[p];
            } else if (bpp == 2) {
                std::uint16_t w;
                std::memcpy(&w, src + 2 * p, 2);
                u = w;
            } else {
                std::memcpy(&u, src + 4 * p, 4);
            }
            u = (u >> shift) & mask;
            std::int64_t v = u;
            if (is_signed && (v & sign_bit)) v -= 2 * sign_bit;
            double hu = std::round(f.slope * static_cast<double>(v) + f.intercept);
            if (hu < -32768.0 || hu > 32767.0) {
                ++clipped;
                hu = std::clamp(hu, -32768.0, 32767.0);
            }
            img[p] = static_cast<std::int16_t>(hu);
        }
    }
    return out;
}

}  // namespace trident::dicom::detail
