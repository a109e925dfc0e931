#pragma once
// Shared by the GUI tests: the QA site with the bundled plugins, and a small phantom per test process.
#include <filesystem>
#include <string>

#include "../unit/test_files.hpp"
#include "trident/kernel/site_config.hpp"
#include "trident/phantom/phantom.hpp"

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

}  // namespace trident::test
