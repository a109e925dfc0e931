#pragma once
// Shared by the GUI tests: the QA site with the bundled plugins, and a small phantom per test process.
#include <filesystem>
#include <string>

#include "../unit/test_files.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/phantom/phantom.hpp"
#include "trident/phantom/postop.hpp"

namespace trident::test {

// resources/sites/<file>, with the build's plugin folder added.
inline kernel::SiteConfig qaSite(const std::string& file = "qa_gui.json") {
    auto site = kernel::loadSiteConfig(std::filesystem::path(TRIDENT_SOURCE_DIR) / "resources" / "sites" / file);
    site.plugin_dirs.push_back(TRIDENT_PLUGIN_DIR);
    return site;
}

// A small phantom (0.4 mm voxels), written once per test process: ctest runs the tests in parallel,
// each in its own process, so each writes its own.
inline std::filesystem::path phantomDir() {
    static const std::filesystem::path dir = [] {
        static const TempDir tmp;
        const auto d = tmp.path() / "phantom";
        std::filesystem::create_directories(d);
        phantom::PhantomOptions o;
        o.voxel_mm = 0.4;
        phantom::writePhantom(phantom::generateJawPhantom(o), d);
        return d;
    }();
    return dir;
}

// A post-operative CBCT of the case's phantom with an implant of `diameter` from `entry` to `apex` (pre-op
// image frame), the jaw repositioned in the scanner (a few degrees, a few mm) and a small field of view,
// written as a DICOM series into `dir_path`.
inline std::filesystem::path writePostopScan(const std::filesystem::path& dir_path, const Eigen::Vector3d& entry,
                                             const Eigen::Vector3d& apex, double diameter) {
    phantom::PhantomOptions preop;
    preop.voxel_mm = 0.4;
    phantom::PostopOptions o;
    o.seed = 5;
    o.postop_to_preop = phantom::rigidFromEuler(2.0, -3.0, 4.0, {2.0, -1.5, 2.5});
    o.fov_centre_mm = o.postop_to_preop.inverse() * (entry + Eigen::Vector3d(2.0, -1.0, -5.0));
    const auto scan = phantom::generatePostopPhantom(preop, {entry, apex, diameter}, o);
    phantom::PhantomTruth uids;
    uids.series_uid = "1.2.826.0.1.3680043.10.1099.2.1";
    uids.study_uid = "1.2.826.0.1.3680043.10.1099.2.2";
    uids.frame_of_reference_uid = "1.2.826.0.1.3680043.10.1099.2.3";
    phantom::writeDicomSeries(scan.volume, uids, dir_path);
    return dir_path;
}

}  // namespace trident::test
