#pragma once
// The implant library (resources/implants/library.json):
//
//   {"note": "...",                                   optional free text
//    "implants": [{"id": "GBL-4.1x10", "system": "Generic bone-level", "line": "regular",
//                  "diameter_mm": 4.1, "length_mm": 10, "platform_mm": 4.1}, ...]}
//
// Every implant key is required; ids are unique; unknown keys are errors naming the file and the
// JSON pointer ("library.json: /implants/2/diameter_mm").
#include <filesystem>
#include <string>
#include <vector>

#include "trident/config/json_reader.hpp"
#include "trident/sdk/planner.hpp"

namespace trident::planning {

struct ImplantLibraryEntry {
    trident::ImplantSpec spec;  // system, id, body diameter, length (platform to apex)
    double platform_mm = 0.0;   // diameter of the prosthetic platform at the entry
    std::string line;           // e.g. "narrow", "regular", "wide"
};

std::vector<ImplantLibraryEntry> readImplantLibrary(const config::JsonReader& root);
std::vector<ImplantLibraryEntry> loadImplantLibrary(const std::filesystem::path& file);
// Throws ConfigError listing the known ids when `id` is not in the library.
const ImplantLibraryEntry& findImplant(const std::vector<ImplantLibraryEntry>& library, const std::string& id);

// The bundled library: <bin>/../share/trident/implants/library.json (install prefix), else the
// source tree's resources/implants/library.json (build tree).
std::filesystem::path defaultImplantLibraryPath();

}  // namespace trident::planning
