#pragma once
// GenICam (PFNC) monochrome pixel formats and their conversion to the SDK's Image. Aravis-free.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "trident/sdk/image.hpp"

namespace trident::genicam {

// What the camera is asked to send. Mono8 arrives as an 8-bit image. Mono10, Mono12 and Mono16 come
// in 16-bit little-endian containers, LSB-aligned; they become Mono16 images scaled to 16 bits
// (value << (16 - bits)), which keeps the SDK's convention that a 16-bit image is the 8-bit scale
// times 256. Mono12Packed (GigE Vision) and Mono12p (USB3 Vision) are two 12-bit pixels in three
// bytes; they are unpacked to the same Mono16 scale.
enum class SensorFormat { Mono8, Mono10, Mono12, Mono12Packed, Mono12p, Mono16 };

std::string_view genicamName(SensorFormat format);  // the PixelFormat enumeration entry, e.g. "Mono12"
std::uint32_t pfncCode(SensorFormat format);         // e.g. 0x01100005 for Mono12
std::optional<SensorFormat> sensorFormatFromName(std::string_view name);
std::optional<SensorFormat> sensorFormatFromPfnc(std::uint32_t code);
// Bytes the camera sends for a width x height image.
std::size_t rawSize(SensorFormat format, int width, int height);

// Converts one received image. Returns nullopt and sets `error` when the buffer is too small or
// the size is not positive.
std::optional<Image> convertImage(const void* data, std::size_t size, int width, int height, SensorFormat format,
                                  std::string* error = nullptr);

}  // namespace trident::genicam
