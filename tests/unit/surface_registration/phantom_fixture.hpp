#pragma once
// The phantoms and their extracted enamel surfaces, made once per test process (ctest runs each
// test in its own process; the extraction is the slow part): 0.3 mm voxels for the accuracy and
// the surface checks, 0.5 mm for the refusals, the phantom's default noise (20 HU).
#include <chrono>
#include <map>
#include <memory>

#include "trident/phantom/phantom.hpp"
#include "trident/surface_registration/enamel_surface.hpp"

namespace trident::surface_registration::test {

inline constexpr double kVoxelMm = 0.3;      // accuracy
inline constexpr double kFastVoxelMm = 0.5;  // refusals

struct SharedPhantom {
    phantom::Phantom phantom;
    double phantom_seconds = 0.0;
    EnamelSurface surface;  // extracted by sharedSurface()
};

inline SharedPhantom& cached(double voxel_mm) {
    static std::map<double, std::unique_ptr<SharedPhantom>> cache;
    auto& slot = cache[voxel_mm];
    if (!slot) {
        slot = std::make_unique<SharedPhantom>();
        const auto start = std::chrono::steady_clock::now();
        phantom::PhantomOptions options;
        options.voxel_mm = voxel_mm;
        slot->phantom = phantom::generateJawPhantom(options);
        slot->phantom_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return *slot;
}

// The phantom alone (no surface extraction).
inline const phantom::Phantom& sharedJaw(double voxel_mm = kVoxelMm) { return cached(voxel_mm).phantom; }

// The phantom with its enamel surface.
inline const SharedPhantom& sharedPhantom(double voxel_mm = kVoxelMm) {
    SharedPhantom& s = cached(voxel_mm);
    if (s.surface.triangles().empty()) s.surface = extractEnamelSurface(s.phantom.volume);
    return s;
}

}  // namespace trident::surface_registration::test
