#pragma once
// The site the experiment's library tests run with: the default roles, with the build's plugin folder
// (a test binary lives in tests/bin, away from the bundled lib/trident/plugins next to bin/trident).
#include "trident/kernel/session.hpp"

namespace trident::test {

inline kernel::SiteConfig experimentSite() {
    auto site = kernel::defaultSite();
    site.plugin_dirs.push_back(TRIDENT_PLUGIN_DIR);
    return site;
}

// One session for the whole test binary (runExperiment only reads it).
inline const kernel::PatientRoles& experimentRoles() {
    static const kernel::Session session(experimentSite());
    return session.roles();
}

}  // namespace trident::test
