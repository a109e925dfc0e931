// OpenIGTLink message encoding and decoding; contents through libOpenIGTLink, the v3 extended
// header and metadata here (see igtl_codec.hpp).
#include "trident/igt/igtl_codec.hpp"

#include <igtlMessageHeader.h>
#include <igtlStatusMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_util.h>

#include <cstring>
#include <mutex>

namespace trident::igt {

namespace {

// libOpenIGTLink's object factory initialises a static list lazily; create every type once under a
// lock so that later New() calls on several threads only read it.
std::mutex& factoryMutex() {
    static std::mutex m;
    return m;
}

template <class T>
typename T::Pointer make() {
    static std::once_flag once;
    std::call_once(once, [] {
        const std::lock_guard<std::mutex> lock(factoryMutex());
        igtl::MessageHeader::New();
        igtl::TransformMessage::New();
        igtl::TrackingDataMessage::New();
        igtl::TrackingDataElement::New();
        igtl::StatusMessage::New();
    });
    const std::lock_guard<std::mutex> lock(factoryMutex());
    return T::New();
}

void putU16(std::string& out, std::uint16_t v) {
    out.push_back(static_cast<char>(v >> 8));
    out.push_back(static_cast<char>(v & 0xFF));
}
void putU32(std::string& out, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xFF));
}
void putU64(std::string& out, std::uint64_t v) {
    for (int s = 56; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xFF));
}
std::uint64_t getU(const char* p, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(p[i]);
    return v;
}
void putFixed(std::string& out, const std::string& s, std::size_t width) {
    std::string f = s.substr(0, width);
    f.resize(width, '\0');
    out += f;
}
std::string getFixed(const char* p, std::size_t width) {
    std::size_t n = 0;
    while (n < width && p[n] != '\0') ++n;
    return {p, n};
}

std::uint64_t crcOf(const char* data, std::size_t size) {
    // crc64() takes a non-const pointer but does not write through it.
    return crc64(reinterpret_cast<unsigned char*>(const_cast<char*>(data)), size, 0ULL);
}

void checkDevice(const std::string& device) {
    if (device.size() > kMaxDeviceName) {
        throw std::invalid_argument("OpenIGTLink device name '" + device + "' is longer than 20 characters");
    }
}

// Header + body from a content block, as header version 1 or 2.
std::string wrap(const std::string& type, const std::string& device, SystemTime time, const char* content,
                 std::size_t content_size, const MetaData& meta, int header_version, std::uint32_t message_id) {
    checkDevice(device);
    std::string body;
    if (header_version >= 2) {
        std::string meta_header, meta_body;
        putU16(meta_header, static_cast<std::uint16_t>(meta.size()));
        for (const auto& [key, value] : meta) {
            if (key.size() > 0xFFFF) throw std::invalid_argument("OpenIGTLink metadata key too long");
            putU16(meta_header, static_cast<std::uint16_t>(key.size()));
            putU16(meta_header, kEncodingUsAscii);
            putU32(meta_header, static_cast<std::uint32_t>(value.size()));
            meta_body += key;
            meta_body += value;
        }
        body.reserve(kExtendedHeaderSize + content_size + meta_header.size() + meta_body.size());
        putU16(body, static_cast<std::uint16_t>(kExtendedHeaderSize));
        putU16(body, static_cast<std::uint16_t>(meta_header.size()));
        putU32(body, static_cast<std::uint32_t>(meta_body.size()));
        putU32(body, message_id);
        body.append(content, content_size);
        body += meta_header;
        body += meta_body;
    } else {
        body.assign(content, content_size);
    }
    std::string out;
    out.reserve(kHeaderSize + body.size());
    putU16(out, static_cast<std::uint16_t>(header_version >= 2 ? 2 : 1));
    putFixed(out, type, 12);
    putFixed(out, device, kMaxDeviceName);
    putU64(out, toIgtlTimestamp(time));
    putU64(out, body.size());
    putU64(out, crcOf(body.data(), body.size()));
    out += body;
    return out;
}

template <class Msg>
std::string packed(Msg& msg, const std::string& type, const std::string& device, SystemTime time,
                   const MetaData& meta, int header_version, std::uint32_t message_id) {
    checkDevice(device);
    msg->SetDeviceName(device.c_str());
    msg->Pack();
    return wrap(type, device, time, static_cast<const char*>(msg->GetPackBodyPointer()),
                static_cast<std::size_t>(msg->GetPackBodySize()), meta, header_version, message_id);
}

void toIgtl(const Eigen::Isometry3d& m, igtl::Matrix4x4& out) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out[r][c] = static_cast<float>(m.matrix()(r, c));
}
Eigen::Isometry3d fromIgtl(const igtl::Matrix4x4& in) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = in[r][c];
    m.row(3) << 0, 0, 0, 1;
    return Eigen::Isometry3d(m);
}

// Feeds a content block to a libOpenIGTLink message through a synthetic version-1 header.
template <class Msg>
typename Msg::Pointer unpackContent(const std::string& type, const std::string& device, const char* content,
                                    std::size_t size) {
    std::string header;
    putU16(header, 1);
    putFixed(header, type, 12);
    putFixed(header, device, kMaxDeviceName);
    putU64(header, 0);
    putU64(header, size);
    putU64(header, crcOf(content, size));
    auto head = make<igtl::MessageHeader>();
    head->InitPack();
    std::memcpy(head->GetPackPointer(), header.data(), kHeaderSize);
    head->Unpack();
    auto msg = make<Msg>();
    msg->SetMessageHeader(head);
    msg->AllocatePack();
    if (static_cast<std::size_t>(msg->GetPackBodySize()) != size) {
        throw ProtocolError(type + " '" + device + "': content of " + std::to_string(size) + " bytes");
    }
    if (size == 0 && type == "TDATA") return msg;  // no elements: nothing to unpack
    if (size > 0) std::memcpy(msg->GetPackBodyPointer(), content, size);
    {
        // Unpacking TDATA creates element objects through the factory.
        const std::lock_guard<std::mutex> lock(factoryMutex());
        if (!(msg->Unpack(1) & igtl::MessageHeader::UNPACK_BODY)) {
            throw ProtocolError(type + " '" + device + "': content could not be unpacked");
        }
    }
    return msg;
}

}  // namespace

std::uint64_t toIgtlTimestamp(SystemTime t) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
    if (ns <= 0) return 0;
    const auto sec = static_cast<std::uint64_t>(ns / 1000000000LL);
    const auto nsec = static_cast<std::uint64_t>(ns % 1000000000LL);
    const std::uint64_t frac = (nsec << 32) / 1000000000ULL;
    return (sec << 32) | (frac & 0xFFFFFFFFULL);
}

SystemTime fromIgtlTimestamp(std::uint64_t ts) {
    const std::uint64_t sec = ts >> 32;
    const std::uint64_t frac = ts & 0xFFFFFFFFULL;
    const std::uint64_t nsec = (frac * 1000000000ULL + (1ULL << 31)) >> 32;
    return SystemTime(std::chrono::duration_cast<SystemTime::duration>(
        std::chrono::seconds(sec) + std::chrono::nanoseconds(nsec)));
}

std::string encodeTransform(const std::string& device, const Eigen::Isometry3d& matrix, SystemTime time,
                            const MetaData& meta, int header_version, std::uint32_t message_id) {
    auto msg = make<igtl::TransformMessage>();
    igtl::Matrix4x4 m;
    toIgtl(matrix, m);
    msg->SetMatrix(m);
    return packed(msg, "TRANSFORM", device, time, meta, header_version, message_id);
}

std::string encodeTrackingData(const std::string& device, const std::vector<TrackingElement>& elements,
                               SystemTime time, const MetaData& meta, int header_version, std::uint32_t message_id) {
    auto msg = make<igtl::TrackingDataMessage>();
    for (const auto& e : elements) {
        checkDevice(e.name);
        auto element = make<igtl::TrackingDataElement>();
        element->SetName(e.name.c_str());
        element->SetType(static_cast<igtlUint8>(e.type));
        igtl::Matrix4x4 m;
        toIgtl(e.matrix, m);
        element->SetMatrix(m);
        msg->AddTrackingDataElement(element);
    }
    return packed(msg, "TDATA", device, time, meta, header_version, message_id);
}

std::string encodeStatus(const std::string& device, const StatusContent& status, SystemTime time,
                         const MetaData& meta, int header_version, std::uint32_t message_id) {
    auto msg = make<igtl::StatusMessage>();
    msg->SetCode(status.code);
    msg->SetSubCode(status.subcode);
    msg->SetErrorName(status.error_name.substr(0, 20).c_str());
    msg->SetStatusString(status.message.c_str());
    return packed(msg, "STATUS", device, time, meta, header_version, message_id);
}

Message decodeMessage(std::string_view bytes) {
    if (bytes.size() < kHeaderSize) throw ProtocolError("OpenIGTLink message shorter than its 58-byte header");
    const char* p = bytes.data();
    Message m;
    m.header_version = static_cast<int>(getU(p, 2));
    m.type = getFixed(p + 2, 12);
    m.device = getFixed(p + 14, kMaxDeviceName);
    m.time = fromIgtlTimestamp(getU(p + 34, 8));
    const std::uint64_t body_size = getU(p + 42, 8);
    const std::uint64_t crc = getU(p + 50, 8);
    if (m.header_version != 1 && m.header_version != 2) {
        throw ProtocolError("OpenIGTLink header version " + std::to_string(m.header_version) + " (expected 1 or 2)");
    }
    if (bytes.size() != kHeaderSize + body_size) {
        throw ProtocolError("OpenIGTLink " + m.type + " '" + m.device + "': body of " + std::to_string(body_size) +
                            " bytes, " + std::to_string(bytes.size() - kHeaderSize) + " present");
    }
    const char* body = p + kHeaderSize;
    if (crcOf(body, body_size) != crc) {
        throw ProtocolError("OpenIGTLink " + m.type + " '" + m.device + "': CRC mismatch");
    }
    m.wire_size = bytes.size();
    const char* content = body;
    std::size_t content_size = body_size;
    if (m.header_version == 2) {
        if (body_size < kExtendedHeaderSize) throw ProtocolError("OpenIGTLink v3 body shorter than its extended header");
        const std::size_t ext_size = getU(body, 2);
        const std::size_t meta_header_size = getU(body + 2, 2);
        const std::size_t meta_size = getU(body + 4, 4);
        m.message_id = static_cast<std::uint32_t>(getU(body + 8, 4));
        if (ext_size < kExtendedHeaderSize || ext_size + meta_header_size + meta_size > body_size) {
            throw ProtocolError("OpenIGTLink " + m.type + " '" + m.device + "': extended header sizes (" +
                                std::to_string(ext_size) + ", " + std::to_string(meta_header_size) + ", " +
                                std::to_string(meta_size) + ") exceed the body of " + std::to_string(body_size));
        }
        content = body + ext_size;
        content_size = body_size - ext_size - meta_header_size - meta_size;
        if (meta_header_size >= 2) {
            const char* mh = content + content_size;
            const std::size_t count = getU(mh, 2);
            if (meta_header_size != 2 + 8 * count) {
                throw ProtocolError("OpenIGTLink " + m.type + " '" + m.device + "': metadata header of " +
                                    std::to_string(meta_header_size) + " bytes for " + std::to_string(count) +
                                    " entries");
            }
            const char* md = mh + meta_header_size;
            std::size_t used = 0;
            for (std::size_t i = 0; i < count; ++i) {
                const std::size_t key_size = getU(mh + 2 + 8 * i, 2);
                const std::size_t value_size = getU(mh + 2 + 8 * i + 4, 4);
                if (used + key_size + value_size > meta_size) {
                    throw ProtocolError("OpenIGTLink " + m.type + " '" + m.device + "': metadata entry " +
                                        std::to_string(i) + " overruns the metadata");
                }
                std::string key(md + used, key_size);
                used += key_size;
                m.meta[key] = std::string(md + used, value_size);
                used += value_size;
            }
        }
    }
    if (m.type == "TRANSFORM") {
        auto msg = unpackContent<igtl::TransformMessage>(m.type, m.device, content, content_size);
        igtl::Matrix4x4 mat;
        msg->GetMatrix(mat);
        m.transform = fromIgtl(mat);
    } else if (m.type == "TDATA") {
        auto msg = unpackContent<igtl::TrackingDataMessage>(m.type, m.device, content, content_size);
        for (int i = 0; i < msg->GetNumberOfTrackingDataElements(); ++i) {
            igtl::TrackingDataElement::Pointer e;
            msg->GetTrackingDataElement(i, e);
            igtl::Matrix4x4 mat;
            e->GetMatrix(mat);
            m.tracking.push_back({e->GetName(), e->GetType(), fromIgtl(mat)});
        }
    } else if (m.type == "STATUS") {
        // libOpenIGTLink reads the 30-byte status header (code, subcode, error name) and then a NUL-terminated
        // string without checking the content size: refuse what would make it read past the content.
        constexpr std::size_t kStatusHeaderSize = 30;
        if (content_size <= kStatusHeaderSize ||
            std::memchr(content + kStatusHeaderSize, '\0', content_size - kStatusHeaderSize) == nullptr) {
            throw ProtocolError("OpenIGTLink STATUS '" + m.device + "': content of " + std::to_string(content_size) +
                                " bytes, expected a 30-byte header and a NUL-terminated status string");
        }
        auto msg = unpackContent<igtl::StatusMessage>(m.type, m.device, content, content_size);
        m.status = StatusContent{msg->GetCode(), msg->GetSubCode(), msg->GetErrorName(), msg->GetStatusString()};
    }
    return m;
}

void StreamDecoder::feed(const char* data, std::size_t size) {
    if (offset_ > 0 && offset_ >= buffer_.size() / 2) {
        buffer_.erase(0, offset_);
        offset_ = 0;
    }
    buffer_.append(data, size);
}

std::optional<Message> StreamDecoder::next() {
    const std::size_t available = buffer_.size() - offset_;
    if (available < kHeaderSize) return std::nullopt;
    const std::uint64_t body_size = getU(buffer_.data() + offset_ + 42, 8);
    if (body_size > (1ULL << 31)) throw ProtocolError("OpenIGTLink body size " + std::to_string(body_size) + " is implausible");
    if (available < kHeaderSize + body_size) return std::nullopt;
    const std::string_view one(buffer_.data() + offset_, kHeaderSize + body_size);
    offset_ += one.size();
    return decodeMessage(one);
}

}  // namespace trident::igt
