#include "trident/genicam/pixels.hpp"

#include <array>
#include <cstring>

namespace trident::genicam {
namespace {

struct FormatInfo {
    SensorFormat format;
    std::string_view name;
    std::uint32_t pfnc;
    int bits;         // significant bits per pixel
    int packed_bits;  // bits each pixel takes on the wire
};

constexpr std::array<FormatInfo, 6> kFormats = {{
    {SensorFormat::Mono8, "Mono8", 0x01080001u, 8, 8},
    {SensorFormat::Mono10, "Mono10", 0x01100003u, 10, 16},
    {SensorFormat::Mono12, "Mono12", 0x01100005u, 12, 16},
    {SensorFormat::Mono12Packed, "Mono12Packed", 0x010C0006u, 12, 12},
    {SensorFormat::Mono12p, "Mono12p", 0x010C0047u, 12, 12},
    {SensorFormat::Mono16, "Mono16", 0x01100007u, 16, 16},
}};

const FormatInfo& info(SensorFormat f) {
    for (const auto& i : kFormats)
        if (i.format == f) return i;
    return kFormats[0];
}

}  // namespace

std::string_view genicamName(SensorFormat format) { return info(format).name; }
std::uint32_t pfncCode(SensorFormat format) { return info(format).pfnc; }

std::optional<SensorFormat> sensorFormatFromName(std::string_view name) {
    for (const auto& i : kFormats)
        if (i.name == name) return i.format;
    return std::nullopt;
}

std::optional<SensorFormat> sensorFormatFromPfnc(std::uint32_t code) {
    for (const auto& i : kFormats)
        if (i.pfnc == code) return i.format;
    return std::nullopt;
}

std::size_t rawSize(SensorFormat format, int width, int height) {
    if (width <= 0 || height <= 0) return 0;
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    return (pixels * static_cast<std::size_t>(info(format).packed_bits) + 7) / 8;
}

std::optional<Image> convertImage(const void* data, std::size_t size, int width, int height, SensorFormat format,
                                  std::string* error) {
    const auto fail = [&](std::string why) -> std::optional<Image> {
        if (error) *error = std::move(why);
        return std::nullopt;
    };
    if (width <= 0 || height <= 0) return fail("image size " + std::to_string(width) + "x" + std::to_string(height));
    const std::size_t need = rawSize(format, width, height);
    if (!data || size < need)
        return fail(std::string(genicamName(format)) + " " + std::to_string(width) + "x" + std::to_string(height) +
                    " needs " + std::to_string(need) + " bytes, the buffer has " + std::to_string(size));
    const auto* in = static_cast<const std::uint8_t*>(data);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    Image img;
    img.width = width;
    img.height = height;
    if (format == SensorFormat::Mono8) {
        img.format = PixelFormat::Mono8;
        img.bytes.assign(in, in + pixels);
        return img;
    }
    img.format = PixelFormat::Mono16;
    img.bytes.resize(pixels * 2);
    std::uint16_t* out = reinterpret_cast<std::uint16_t*>(img.bytes.data());
    const int shift = 16 - info(format).bits;
    switch (format) {
        case SensorFormat::Mono10:
        case SensorFormat::Mono12:
        case SensorFormat::Mono16:
            for (std::size_t i = 0; i < pixels; ++i) {
                const auto v = static_cast<std::uint16_t>(in[2 * i] | (in[2 * i + 1] << 8));  // little-endian
                out[i] = static_cast<std::uint16_t>(v << shift);
            }
            break;
        case SensorFormat::Mono12Packed:
            // GigE Vision: byte 0 = A[11:4], byte 1 = B[3:0] << 4 | A[3:0], byte 2 = B[11:4].
            for (std::size_t i = 0, j = 0; i < pixels; i += 2, j += 3) {
                const unsigned a = (in[j] << 4) | (in[j + 1] & 0x0F);
                out[i] = static_cast<std::uint16_t>(a << 4);
                if (i + 1 < pixels) {
                    const unsigned b = (in[j + 2] << 4) | (in[j + 1] >> 4);
                    out[i + 1] = static_cast<std::uint16_t>(b << 4);
                }
            }
            break;
        case SensorFormat::Mono12p:
            // PFNC: the pixels are a little-endian bit stream, A in bits 0-11, B in bits 12-23.
            for (std::size_t i = 0, j = 0; i < pixels; i += 2, j += 3) {
                const unsigned a = in[j] | ((in[j + 1] & 0x0F) << 8);
                out[i] = static_cast<std::uint16_t>(a << 4);
                if (i + 1 < pixels) {
                    const unsigned b = (in[j + 1] >> 4) | (in[j + 2] << 4);
                    out[i + 1] = static_cast<std::uint16_t>(b << 4);
                }
            }
            break;
        case SensorFormat::Mono8: break;
    }
    return img;
}

}  // namespace trident::genicam
