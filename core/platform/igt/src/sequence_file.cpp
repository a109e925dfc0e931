// PLUS sequence files (MetaImage header with per-frame fields): reader and streaming writer.
#include "trident/igt/sequence_file.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>
#include <tuple>

#include "trident/sdk/errors.hpp"

namespace trident::igt {

namespace {

constexpr std::size_t kDimSizeWidth = 32;  // room to patch "0 0 N" in place

std::string trim(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
    while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
    return std::string(s.substr(b, e - b));
}

std::vector<std::string> splitWords(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    std::string w;
    while (in >> w) out.push_back(w);
    return out;
}

std::optional<double> parseDouble(const std::string& s) {
    if (s.empty()) return std::nullopt;
    const char* b = s.data();
    const char* e = b + s.size();
    if (*b == '+') ++b;
    double v = 0;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return std::nullopt;
    return v;
}

std::optional<std::int64_t> parseInt(const std::string& s) {
    std::int64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
    return v;
}

std::string showValue(const std::string& s) {
    const std::string shown = s.size() > 60 ? s.substr(0, 57) + "..." : s;
    return "\"" + shown + "\"";
}

std::size_t elementBytes(const std::string& type) {
    static const std::map<std::string, std::size_t> sizes = {
        {"MET_CHAR", 1},  {"MET_UCHAR", 1}, {"MET_SHORT", 2}, {"MET_USHORT", 2}, {"MET_INT", 4},
        {"MET_UINT", 4},  {"MET_LONG", 4},  {"MET_ULONG", 4}, {"MET_LONG_LONG", 8}, {"MET_ULONG_LONG", 8},
        {"MET_FLOAT", 4}, {"MET_DOUBLE", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

// Splits "FrameNNNN_rest" after "Seq_".
bool splitFrameField(const std::string& key, std::size_t& index, std::string& field) {
    static const std::string prefix = "Seq_Frame";
    if (key.rfind(prefix, 0) != 0) return false;
    std::size_t i = prefix.size();
    const std::size_t digits_begin = i;
    while (i < key.size() && key[i] >= '0' && key[i] <= '9') ++i;
    if (i == digits_begin || i >= key.size() || key[i] != '_') return false;
    const auto n = parseInt(key.substr(digits_begin, i - digits_begin));
    if (!n) return false;
    index = static_cast<std::size_t>(*n);
    field = key.substr(i + 1);
    return !field.empty();
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct PendingFrame {
    SequenceFrame frame;
    bool has_timestamp = false;
    std::map<std::string, std::pair<std::string, std::size_t>> statuses;  // name -> (value, line)
    std::map<std::string, std::pair<std::string, std::size_t>> tool_statuses;
    std::map<std::string, std::pair<std::string, std::size_t>> poses;
    std::map<std::string, std::pair<std::string, std::size_t>> fres;
};

}  // namespace

std::string_view toString(PlusStatus s) {
    switch (s) {
        case PlusStatus::OK: return "OK";
        case PlusStatus::MISSING: return "MISSING";
        case PlusStatus::INVALID: return "INVALID";
    }
    return "INVALID";
}

std::optional<PlusStatus> plusStatusFromString(std::string_view s) {
    if (s == "OK") return PlusStatus::OK;
    if (s == "MISSING" || s == "OUT_OF_VIEW") return PlusStatus::MISSING;
    static const std::set<std::string_view> invalid = {"INVALID",   "OUT_OF_VOLUME", "SWITCH1_IS_ON", "SWITCH2_IS_ON",
                                                       "SWITCH3_IS_ON", "REQ_TIMEOUT", "PATH_NOT_FOUND", "UNKNOWN"};
    if (invalid.count(s)) return PlusStatus::INVALID;
    return std::nullopt;
}

PlusStatus plusStatusOf(ToolStatus s) {
    if (isUsable(s)) return PlusStatus::OK;
    if (s == ToolStatus::MISSING) return PlusStatus::MISSING;
    return PlusStatus::INVALID;
}

std::string formatMatrix(const Eigen::Isometry3d& m) {
    std::ostringstream o;
    o << std::setprecision(17);
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            if (r || c) o << ' ';
            const double v = m.matrix()(r, c);
            o << (v == 0.0 ? 0.0 : v);  // no "-0"
        }
    }
    return o.str();
}

std::vector<std::string> Sequence::transformNames() const {
    std::set<std::string> names;
    for (const auto& f : frames)
        for (const auto& [name, t] : f.transforms) names.insert(name);
    return {names.begin(), names.end()};
}

std::optional<std::string> Sequence::headerValue(const std::string& key) const {
    for (const auto& [k, v] : header)
        if (k == key) return v;
    return std::nullopt;
}

Sequence readSequence(const std::filesystem::path& file) {
    const std::string name = file.string();
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(name, "cannot open the sequence file");
    const auto at = [&](std::size_t line) { return name + ":" + std::to_string(line); };

    Sequence seq;
    seq.file = file;
    std::map<std::size_t, PendingFrame> pending;
    std::set<std::string> header_keys;
    std::string raw;
    std::size_t line_no = 0;
    bool ended = false;
    std::size_t last_line = 0;
    std::streamoff data_offset = 0;
    while (std::getline(in, raw)) {
        ++line_no;
        const std::string line = trim(raw);
        if (line.empty()) continue;
        last_line = line_no;
        const auto eq = line.find('=');
        if (eq == std::string::npos) {
            throw ConfigError(at(line_no), "expected a \"Key = Value\" line, got " + showValue(line));
        }
        const std::string key = trim(std::string_view(line).substr(0, eq));
        const std::string value = trim(std::string_view(line).substr(eq + 1));
        if (key.empty()) throw ConfigError(at(line_no), "a header line without a key: " + showValue(line));
        std::size_t index = 0;
        std::string field;
        if (splitFrameField(key, index, field)) {
            auto& p = pending[index];
            if (p.frame.line == 0) {
                p.frame.index = index;
                p.frame.line = line_no;
            }
            if (field == "Timestamp") {
                const auto v = parseDouble(value);
                if (!v) throw ConfigError(at(line_no), key + ": expected a number (seconds), got " + showValue(value));
                p.frame.timestamp_s = *v;
                p.has_timestamp = true;
            } else if (field == "UnfilteredTimestamp") {
                if (!value.empty()) {
                    const auto v = parseDouble(value);
                    if (!v) throw ConfigError(at(line_no), key + ": expected a number (seconds), got " + showValue(value));
                    p.frame.unfiltered_timestamp_s = *v;
                }
            } else if (field == "FrameNumber") {
                const auto v = parseInt(value);
                if (!v || *v < 0) throw ConfigError(at(line_no), key + ": expected a frame number >= 0, got " + showValue(value));
                p.frame.frame_number = static_cast<std::uint64_t>(*v);
            } else if (field == "ImageStatus") {
                p.frame.image_status = value;
            } else if (field == "CameraStatus") {
                for (const auto& word : splitWords(value)) {
                    const auto colon = word.rfind(':');
                    const auto status = colon == std::string::npos ? std::nullopt
                                                                    : cameraStatusFromString(word.substr(colon + 1));
                    if (!status || colon == 0) {
                        throw ConfigError(at(line_no), key + ": expected camera:STATUS entries (OK, BLOCKED, MISSING, "
                                                             "DESYNC), got " + showValue(word));
                    }
                    p.frame.cameras[word.substr(0, colon)] = *status;
                }
            } else if (endsWith(field, "TransformStatus")) {
                p.statuses[field.substr(0, field.size() - 15)] = {value, line_no};
            } else if (endsWith(field, "TransformToolStatus")) {
                p.tool_statuses[field.substr(0, field.size() - 19)] = {value, line_no};
            } else if (endsWith(field, "TransformPose")) {
                p.poses[field.substr(0, field.size() - 13)] = {value, line_no};
            } else if (endsWith(field, "TransformFreMm")) {
                p.fres[field.substr(0, field.size() - 14)] = {value, line_no};
            } else if (endsWith(field, "Transform") && field.size() > 9) {
                const std::string tname = field.substr(0, field.size() - 9);
                const auto words = splitWords(value);
                if (words.size() != 16) {
                    throw ConfigError(at(line_no), key + ": expected 16 numbers (a row-major 4x4 matrix), got " +
                                                       std::to_string(words.size()) + " values");
                }
                Eigen::Matrix4d m;
                for (int i = 0; i < 16; ++i) {
                    const auto v = parseDouble(words[static_cast<std::size_t>(i)]);
                    if (!v) {
                        throw ConfigError(at(line_no), key + ": value " + std::to_string(i + 1) +
                                                           " is not a finite number: " + showValue(words[static_cast<std::size_t>(i)]));
                    }
                    m(i / 4, i % 4) = *v;
                }
                if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
                    throw ConfigError(at(line_no), key + ": the last row must be 0 0 0 1");
                }
                SequenceTransform t;
                t.matrix = Eigen::Isometry3d(m);
                t.line = line_no;
                p.frame.transforms[tname] = t;
            } else {
                p.frame.other_fields[field] = value;
            }
            continue;
        }
        if (!header_keys.insert(key).second) throw ConfigError(at(line_no), "duplicate header field " + key);
        seq.header.emplace_back(key, value);
        if (key == "DimSize") {
            const auto words = splitWords(value);
            if (words.size() < 2 || words.size() > 3) {
                throw ConfigError(at(line_no), "DimSize: expected 2 or 3 sizes, got " + showValue(value));
            }
            for (std::size_t i = 0; i < words.size(); ++i) {
                const auto v = parseInt(words[i]);
                if (!v || *v < 0) throw ConfigError(at(line_no), "DimSize: expected sizes >= 0, got " + showValue(value));
                seq.dim_size[i] = *v;
            }
        } else if (key == "ObjectType" && value != "Image") {
            throw ConfigError(at(line_no), "ObjectType: expected Image, got " + showValue(value));
        } else if (key == "NDims" && value != "3" && value != "2") {
            throw ConfigError(at(line_no), "NDims: expected 3 (2-D images over time), got " + showValue(value));
        } else if (key == "ElementDataFile") {
            seq.element_data_file = value;
            ended = true;
            data_offset = in.tellg();
            break;
        }
    }
    if (line_no == 0) throw ConfigError(name, "the sequence file is empty");
    if (!ended) {
        throw ConfigError(at(last_line), "truncated sequence file: no \"ElementDataFile\" line after the last field "
                                         "(was the recording closed?)");
    }
    if (!header_keys.count("ObjectType")) throw ConfigError(name + ":1", "required header field ObjectType is missing");
    if (!header_keys.count("DimSize")) throw ConfigError(at(line_no), "required header field DimSize is missing");
    if (seq.element_data_file.empty()) throw ConfigError(at(line_no), "ElementDataFile: expected LOCAL, NONE or a file name");

    // Frames, in index order; indices must be 0..N-1.
    std::size_t expect = 0;
    for (auto& [index, p] : pending) {
        auto& f = p.frame;
        if (index != expect) {
            throw ConfigError(at(f.line), "frame Seq_Frame" + std::to_string(index) + " follows frame " +
                                              (expect == 0 ? std::string("(none)") : std::to_string(expect - 1)) +
                                              "; frame " + std::to_string(expect) + " is missing");
        }
        ++expect;
        if (!p.has_timestamp) {
            throw ConfigError(at(f.line), "frame " + std::to_string(index) + ": required field Seq_Frame" +
                                              std::to_string(index) + "_Timestamp is missing");
        }
        for (auto& [tname, t] : f.transforms) {
            const auto st = p.statuses.find(tname);
            if (st == p.statuses.end()) {
                throw ConfigError(at(t.line), "frame " + std::to_string(index) + ": transform " + tname +
                                                  " has no " + tname + "TransformStatus field");
            }
            const auto ps = plusStatusFromString(st->second.first);
            if (!ps) {
                throw ConfigError(at(st->second.second), tname + "TransformStatus: expected OK, MISSING or INVALID, got " +
                                                             showValue(st->second.first));
            }
            t.status = *ps;
            t.has_pose = t.status != PlusStatus::MISSING;
            if (const auto ts = p.tool_statuses.find(tname); ts != p.tool_statuses.end()) {
                const auto s = toolStatusFromString(ts->second.first);
                if (!s) {
                    throw ConfigError(at(ts->second.second), tname + "TransformToolStatus: expected a Trident tool "
                                                                     "status (OK, DEGRADED, ...), got " +
                                                                 showValue(ts->second.first));
                }
                t.tool_status = *s;
            }
            if (const auto pp = p.poses.find(tname); pp != p.poses.end()) {
                if (pp->second.first != "NONE") {
                    throw ConfigError(at(pp->second.second), tname + "TransformPose: expected NONE, got " +
                                                                 showValue(pp->second.first));
                }
                t.has_pose = false;
            }
            if (const auto fr = p.fres.find(tname); fr != p.fres.end()) {
                const auto v = parseDouble(fr->second.first);
                if (!v || *v < 0) {
                    throw ConfigError(at(fr->second.second), tname + "TransformFreMm: expected a number >= 0, got " +
                                                                 showValue(fr->second.first));
                }
                t.fre_mm = *v;
            }
        }
        for (const auto& [sname, v] : p.statuses) {
            if (!f.transforms.count(sname)) {
                throw ConfigError(at(v.second), "frame " + std::to_string(index) + ": " + sname +
                                                    "TransformStatus without a " + sname + "Transform field");
            }
        }
        seq.frames.push_back(std::move(f));
    }
    const std::int64_t nframes = static_cast<std::int64_t>(seq.frames.size());
    const bool three = seq.dim_size[2] != 0 || splitWords(seq.headerValue("DimSize").value_or("")).size() == 3;
    if (three && seq.dim_size[2] != nframes) {
        std::size_t dim_line = 0;
        // Locate the DimSize line again for the message.
        std::ifstream again(file);
        std::string l;
        for (std::size_t n = 1; std::getline(again, l); ++n) {
            if (trim(l).rfind("DimSize", 0) == 0) {
                dim_line = n;
                break;
            }
        }
        throw ConfigError(at(dim_line), "DimSize gives " + std::to_string(seq.dim_size[2]) + " frames, the file has " +
                                            std::to_string(nframes) + " Seq_Frame entries");
    }
    // Image data: present and complete when the frames have pixels.
    const bool compressed = seq.headerValue("CompressedData").value_or("False") == "True";
    if (seq.dim_size[0] > 0 && seq.dim_size[1] > 0 && seq.element_data_file == "LOCAL" && !compressed) {
        const std::string type = seq.headerValue("ElementType").value_or("MET_UCHAR");
        const std::size_t bytes = elementBytes(type);
        if (bytes == 0) throw ConfigError(name, "ElementType: unknown MetaImage element type " + showValue(type));
        const auto channels = parseInt(seq.headerValue("ElementNumberOfChannels").value_or("1")).value_or(1);
        if (channels < 1) throw ConfigError(name, "ElementNumberOfChannels: expected a number >= 1");
        // The sizes come from the file: multiply without overflow (DimSize = 4000000000 4000000000 0).
        std::uintmax_t expected = 0;
        if (__builtin_mul_overflow(static_cast<std::uintmax_t>(seq.dim_size[0]), static_cast<std::uintmax_t>(seq.dim_size[1]), &expected) ||
            __builtin_mul_overflow(expected, static_cast<std::uintmax_t>(std::max<std::int64_t>(nframes, 1)), &expected) ||
            __builtin_mul_overflow(expected, bytes, &expected) ||
            __builtin_mul_overflow(expected, static_cast<std::uintmax_t>(channels), &expected)) {
            throw ConfigError(at(line_no), "DimSize: the image data size overflows (" + showValue(seq.headerValue("DimSize").value_or("")) + ")");
        }
        const auto size = std::filesystem::file_size(file);
        const auto have = data_offset < 0 ? 0 : size - static_cast<std::uintmax_t>(data_offset);
        if (have < expected) {
            throw ConfigError(at(line_no), "truncated sequence file: the image data after ElementDataFile holds " +
                                               std::to_string(have) + " bytes, DimSize needs " + std::to_string(expected));
        }
    }
    return seq;
}

SequenceWriter::SequenceWriter(const std::filesystem::path& file, SequenceWriterOptions options)
    : file_(file), options_(std::move(options)) {
    out_.open(file, std::ios::binary | std::ios::trunc);
    if (!out_) throw ConfigError(file.string(), "cannot create the sequence file");
    out_ << "ObjectType = Image\n"
            "NDims = 3\n"
            "AnatomicalOrientation = RAI\n"
            "BinaryData = True\n"
            "BinaryDataByteOrderMSB = False\n"
            "CenterOfRotation = 0 0 0\n"
            "CompressedData = False\n";
    out_ << "DimSize = ";
    dim_pos_ = out_.tellp();
    out_ << std::left << std::setw(static_cast<int>(kDimSizeWidth)) << "0 0 0" << "\n";
    out_ << "ElementNumberOfChannels = 1\n"
            "ElementSpacing = 1 1 1\n"
            "ElementType = MET_UCHAR\n"
            "Kinds = domain domain list\n"
            "Offset = 0 0 0\n"
            "TransformMatrix = 1 0 0 0 1 0 0 0 1\n"
            "UltrasoundImageOrientation = ??\n"
            "UltrasoundImageType = BRIGHTNESS\n";
    for (const auto& [k, v] : options_.header) out_ << k << " = " << v << "\n";
    if (!out_) throw ConfigError(file.string(), "cannot write the sequence file");
    header_end_ = static_cast<std::streamoff>(out_.tellp());
}

SequenceWriter::~SequenceWriter() {
    try {
        close();
    } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
    }
}

void SequenceWriter::append(const SequenceFrame& frame) {
    if (closed_) throw std::logic_error("SequenceWriter: append after close");
    std::ostringstream o;
    o << std::setprecision(17);
    char prefix[32];
    std::snprintf(prefix, sizeof prefix, "Seq_Frame%04zu_", frames_);
    if (frame.frame_number) o << prefix << "FrameNumber = " << *frame.frame_number << "\n";
    o << prefix << "Timestamp = " << frame.timestamp_s << "\n";
    o << prefix << "UnfilteredTimestamp = " << frame.unfiltered_timestamp_s.value_or(frame.timestamp_s) << "\n";
    for (const auto& [name, t] : frame.transforms) {
        o << prefix << name << "Transform = " << formatMatrix(t.has_pose ? t.matrix : Eigen::Isometry3d::Identity())
          << "\n";
        o << prefix << name << "TransformStatus = " << toString(t.status) << "\n";
        if (t.tool_status) o << prefix << name << "TransformToolStatus = " << toString(*t.tool_status) << "\n";
        if (!t.has_pose && t.status != PlusStatus::MISSING) o << prefix << name << "TransformPose = NONE\n";
        if (t.fre_mm) o << prefix << name << "TransformFreMm = " << *t.fre_mm << "\n";
    }
    if (!frame.cameras.empty()) {
        o << prefix << "CameraStatus =";
        for (const auto& [cam, s] : frame.cameras) o << " " << cam << ":" << toString(s);
        o << "\n";
    }
    for (const auto& [k, v] : frame.other_fields) o << prefix << k << " = " << v << "\n";
    o << prefix << "ImageStatus = " << (frame.image_status.empty() ? "INVALID" : frame.image_status) << "\n";
    out_ << o.str();
    if (options_.flush_each_frame) out_.flush();
    if (!out_) {
        const int error = errno;
        const std::size_t kept = salvage();
        throw ConfigError(file_.string(), "recording stopped at frame " + std::to_string(frames_) + ": " +
                                              (error == ENOSPC ? "the disk is full" : "a write failed") +
                                              "; the file was finished with the " + std::to_string(kept) +
                                              " complete frames before, readable");
    }
    ++frames_;
}

// The footer and the frame count of a file whose complete frames end at the put position.
void SequenceWriter::finish(std::size_t frames) {
    out_ << "ElementDataFile = LOCAL\n";
    const auto end = out_.tellp();
    out_.seekp(dim_pos_);
    out_ << std::left << std::setw(static_cast<int>(kDimSizeWidth)) << ("0 0 " + std::to_string(frames));
    out_.seekp(end);
    out_.close();
}

void SequenceWriter::close() {
    if (closed_) return;
    closed_ = true;
    finish(frames_);
    if (out_.fail()) throw ConfigError(file_.string(), "cannot finish the sequence file");
}

namespace {

// The end of the last frame complete before `limit` in `file` (its "Seq_FrameNNNN_ImageStatus" line, the
// last of every frame, ends with a newline) and the number of frames up to it; {header_end, 0} when none.
std::pair<std::streamoff, std::size_t> lastCompleteFrame(const std::filesystem::path& file, std::streamoff header_end,
                                                         std::streamoff limit) {
    constexpr std::streamoff kWindow = 1 << 16;  // far more than one frame's fields
    const std::streamoff from = std::max(header_end, limit - kWindow);
    std::ifstream in(file, std::ios::binary);
    in.seekg(from);
    std::string tail(static_cast<std::size_t>(std::max<std::streamoff>(0, limit - from)), '\0');
    in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
    tail.resize(static_cast<std::size_t>(in.gcount()));
    for (std::size_t end = tail.rfind('\n'); end != std::string::npos && end > 0; end = tail.rfind('\n', end - 1)) {
        const std::size_t begin = tail.rfind('\n', end - 1);
        const std::size_t start = begin == std::string::npos ? 0 : begin + 1;
        const std::string line = tail.substr(start, end - start);
        static const std::string kPrefix = "Seq_Frame";
        const std::size_t underscore = line.find('_', kPrefix.size());
        if (line.rfind(kPrefix, 0) != 0 || underscore == std::string::npos ||
            line.compare(underscore, 15, "_ImageStatus = ") != 0) {
            if (begin == std::string::npos) break;
            continue;
        }
        std::size_t index = 0;
        const auto [p, ec] = std::from_chars(line.data() + kPrefix.size(), line.data() + underscore, index);
        if (ec != std::errc() || p != line.data() + underscore) break;
        return {from + static_cast<std::streamoff>(end) + 1, index + 1};
    }
    return {header_end, 0};
}

}  // namespace

// After a failed write: the bytes on disk hold the frames whose last line they reach (a buffered tail may be
// lost). The file is cut after the last of them and finished; when even the footer does not fit, frames are
// dropped from the end until it does. Returns the frames kept; throws when not even the header stays.
std::size_t SequenceWriter::salvage() {
    closed_ = true;
    out_.close();
    std::error_code ec;
    const auto on_disk = static_cast<std::streamoff>(std::filesystem::file_size(file_, ec));
    if (ec) throw ConfigError(file_.string(), "the sequence file could not be finished: " + ec.message());
    auto [cut, kept] = lastCompleteFrame(file_, header_end_, on_disk);
    for (;;) {
        std::filesystem::resize_file(file_, static_cast<std::uintmax_t>(cut), ec);
        if (ec) break;
        out_.clear();
        out_.open(file_, std::ios::binary | std::ios::in | std::ios::out);
        out_.seekp(0, std::ios::end);
        finish(kept);
        if (!out_.fail()) return kept;
        if (kept == 0) break;
        std::tie(cut, kept) = lastCompleteFrame(file_, header_end_, cut - 1);
    }
    throw ConfigError(file_.string(), "the disk is full and the sequence file could not be finished");
}

}  // namespace trident::igt
