#include "trident/planning/implant_library.hpp"

#include <set>

#include "trident/sdk/errors.hpp"

namespace trident::planning {

std::vector<ImplantLibraryEntry> readImplantLibrary(const config::JsonReader& root) {
    root.expectObject({"note", "implants"});
    (void)root.optionalString("note");
    std::vector<ImplantLibraryEntry> out;
    std::set<std::string> ids;
    for (const auto& e : root.array("implants")) {
        e.expectObject({"id", "system", "line", "diameter_mm", "length_mm", "platform_mm"});
        ImplantLibraryEntry entry;
        entry.spec.id = e.requiredString("id");
        entry.spec.system = e.requiredString("system");
        entry.line = e.requiredString("line");
        entry.spec.diameter_mm = e.requiredNumber("diameter_mm", 1.0, 10.0);
        entry.spec.length_mm = e.requiredNumber("length_mm", 3.0, 30.0);
        entry.platform_mm = e.requiredNumber("platform_mm", 1.0, 10.0);
        if (!ids.insert(entry.spec.id).second) e.fail("id", "duplicate implant id '" + entry.spec.id + "'");
        out.push_back(std::move(entry));
    }
    if (out.empty()) root.fail("implants", "expected at least one implant");
    return out;
}

std::vector<ImplantLibraryEntry> loadImplantLibrary(const std::filesystem::path& file) {
    const config::Json j = config::readJsonFile(file);
    return readImplantLibrary(config::JsonReader(j, file.string()));
}

const ImplantLibraryEntry& findImplant(const std::vector<ImplantLibraryEntry>& library, const std::string& id) {
    for (const auto& e : library) {
        if (e.spec.id == id) return e;
    }
    std::string known;
    for (const auto& e : library) known += (known.empty() ? "" : ", ") + e.spec.id;
    throw ConfigError("implant library", "unknown implant '" + id + "'; known: " + known);
}

std::filesystem::path defaultImplantLibraryPath() {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const auto installed = (exe.parent_path() / ".." / "share" / "trident" / "implants" / "library.json")
                                   .lexically_normal();
        if (std::filesystem::is_regular_file(installed, ec)) return installed;
    }
    return std::filesystem::path(TRIDENT_SOURCE_RESOURCES) / "implants" / "library.json";
}

}  // namespace trident::planning
