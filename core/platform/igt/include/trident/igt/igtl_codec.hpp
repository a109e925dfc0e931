#pragma once
// OpenIGTLink messages on the wire: TRANSFORM, TDATA and STATUS, in header version 1 (protocol
// v1/v2: header + content) or header version 2 (protocol v3: header + extended header + content +
// metadata header + metadata).
//
// The message contents are packed and unpacked by Debian's libOpenIGTLink 1.11 (protocol v2). That
// library has no v3 support, so the extended header and the metadata are encoded here, after the
// public OpenIGTLink v3 specification (Documents/Protocol/index.md of the OpenIGTLink project):
//
//   header (58 bytes, big endian): V=2 | TYPE[12] | DEVICE_NAME[20] | TIME_STAMP u64 | BODY_SIZE u64 | CRC64 u64
//   body:  extended header (12 bytes): EXT_HEADER_SIZE u16 (=12) | METADATA_HEADER_SIZE u16 (=2+8n) |
//                                      METADATA_SIZE u32 | MESSAGE_ID u32
//          content (as in v2)
//          metadata header: INDEX_COUNT u16, then n x (KEY_SIZE u16 | VALUE_ENCODING u16 | VALUE_SIZE u32)
//          metadata: KEY_0 VALUE_0 KEY_1 VALUE_1 ...
//   BODY_SIZE counts the whole body; the CRC (ECMA-182 CRC-64) covers the whole body.
//
// Metadata entries are written sorted by key (the reference library packs them that way).
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace trident::igt {

inline constexpr std::size_t kHeaderSize = 58;
inline constexpr std::size_t kExtendedHeaderSize = 12;
inline constexpr std::size_t kMaxDeviceName = 20;
inline constexpr std::uint16_t kEncodingUsAscii = 3;  // IANA MIBenum

using MetaData = std::map<std::string, std::string>;
using SystemTime = std::chrono::system_clock::time_point;

// A malformed message on the wire (bad header, CRC mismatch, impossible sizes).
class ProtocolError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// STATUS codes of the OpenIGTLink specification (the ones Trident uses).
namespace status_code {
inline constexpr int kInvalid = 0;
inline constexpr int kOk = 1;
inline constexpr int kUnknownError = 2;
inline constexpr int kNotFound = 4;
inline constexpr int kTimeOut = 7;
inline constexpr int kOverflow = 8;
inline constexpr int kDisabled = 15;
inline constexpr int kNotPresent = 16;
}  // namespace status_code

struct StatusContent {
    int code = status_code::kOk;
    std::int64_t subcode = 0;
    std::string error_name;  // at most 20 characters on the wire
    std::string message;
};

struct TrackingElement {
    std::string name;  // at most 20 characters
    int type = 2;      // TDATA instrument type: 1 tracker, 2 6D, 3 3D, 4 5D
    Eigen::Isometry3d matrix = Eigen::Isometry3d::Identity();
};

// Wire bytes of one message. `header_version` is 1 (no metadata; `meta` is ignored) or 2.
std::string encodeTransform(const std::string& device, const Eigen::Isometry3d& matrix, SystemTime time,
                            const MetaData& meta, int header_version, std::uint32_t message_id = 0);
std::string encodeTrackingData(const std::string& device, const std::vector<TrackingElement>& elements,
                               SystemTime time, const MetaData& meta, int header_version,
                               std::uint32_t message_id = 0);
std::string encodeStatus(const std::string& device, const StatusContent& status, SystemTime time,
                         const MetaData& meta, int header_version, std::uint32_t message_id = 0);

// One decoded message.
struct Message {
    int header_version = 1;
    std::string type;    // "TRANSFORM", "TDATA", "STATUS", or any other type (content not decoded)
    std::string device;  // device name
    SystemTime time{};
    std::uint32_t message_id = 0;
    MetaData meta;
    std::optional<Eigen::Isometry3d> transform;  // TRANSFORM
    std::vector<TrackingElement> tracking;       // TDATA
    std::optional<StatusContent> status;         // STATUS
    std::size_t wire_size = 0;
};

// Splits a byte stream into messages. Throws ProtocolError on a malformed message.
class StreamDecoder {
public:
    void feed(const char* data, std::size_t size);
    // The next complete message, or nullopt when more bytes are needed.
    std::optional<Message> next();
    std::size_t buffered() const { return buffer_.size() - offset_; }

private:
    std::string buffer_;
    std::size_t offset_ = 0;
};

// Decodes exactly one complete message (header + body).
Message decodeMessage(std::string_view bytes);

// OpenIGTLink 64-bit timestamp (seconds << 32 | fraction) <-> system time.
std::uint64_t toIgtlTimestamp(SystemTime t);
SystemTime fromIgtlTimestamp(std::uint64_t ts);

}  // namespace trident::igt
