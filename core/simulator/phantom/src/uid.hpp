#pragma once
// Reproducible DICOM UIDs: "2.25." followed by a 128-bit number derived from a key (ISO/IEC 9834-8 form,
// which needs no registered root), so the same phantom always gets the same UIDs.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace trident::phantom::detail {

inline std::uint64_t mix64(std::uint64_t z) {  // splitmix64 finaliser
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

inline std::uint64_t hash64(std::string_view text) {  // FNV-1a, then mixed
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (const char c : text) {
        h ^= static_cast<unsigned char>(c);
        h *= 0x100000001b3ULL;
    }
    return mix64(h);
}

inline std::string derivedUid(std::string_view key) {
    const std::uint64_t hi = hash64(key), lo = mix64(hi ^ hash64(std::string(key) + "#lo"));
    // 128-bit value as four 32-bit limbs, most significant first; decimal by repeated division by 10.
    std::array<std::uint64_t, 4> limb{hi >> 32, hi & 0xffffffffULL, lo >> 32, lo & 0xffffffffULL};
    if (limb[0] == 0) limb[0] = 1;  // keep a full-length number
    std::string digits;
    for (;;) {
        bool zero = true;
        std::uint64_t rem = 0;
        for (auto& l : limb) {
            const std::uint64_t cur = (rem << 32) | l;
            l = cur / 10;
            rem = cur % 10;
            zero = zero && l == 0;
        }
        digits.insert(digits.begin(), static_cast<char>('0' + rem));
        if (zero) break;
    }
    return "2.25." + digits;
}

}  // namespace trident::phantom::detail
