// docs/architecture.md against the source tree: the layout section lists exactly the folders of core/ and
// plugins/ that build something (have a CMakeLists.txt), each core row names the libraries its folder
// builds, each plugin row the kinds its descriptor fills; and the page names the SDK version and plugin
// ABI of sdk/version.hpp. The tree itself: core/ is grouped by subsystem (core/<subsystem>/<library>/),
// each library's public headers sit in include/trident/<library>/ and declare namespace trident::<library>.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
// GCC 12 at -O1 (the asan preset) reports -Wmaybe-uninitialized inside <regex>'s own std::function
// members once they are inlined here: a false positive in the library's code, not in this test's.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "trident/sdk/version.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource = TRIDENT_SOURCE_DIR;
constexpr const char* kPage = "docs/architecture.md";
constexpr const char* kLayoutHeading = "Folder layout";

std::string readFile(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file.string());
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t");
    return s.substr(b, e - b + 1);
}

// The cells of a Markdown table row ("| a | b |" -> {"a", "b"}); empty when the line is not a row.
std::vector<std::string> cells(const std::string& line) {
    const std::string t = trim(line);
    if (t.size() < 2 || t.front() != '|') return {};
    std::vector<std::string> out;
    std::string cell;
    for (std::size_t i = 1; i < t.size(); ++i) {
        if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '|') {
            cell += '|';
            ++i;
        } else if (t[i] == '|') {
            out.push_back(trim(cell));
            cell.clear();
        } else {
            cell += t[i];
        }
    }
    return out;
}

// Every `code span` of a cell.
std::set<std::string> codeSpans(const std::string& cell) {
    std::set<std::string> out;
    static const std::regex span("`([^`]+)`");
    for (std::sregex_iterator it(cell.begin(), cell.end(), span), end; it != end; ++it) out.insert((*it)[1]);
    return out;
}

struct LayoutRow {
    std::string folder;              // "core/optical/camera", "plugins/frame_folder"
    std::vector<std::string> cells;  // the whole row
    int line = 0;                    // in the page, 1-based
};

// The rows of the layout section ("## <n>. Folder layout" up to the next "## ") whose first cell is
// `core/<name>` or `plugins/<name>`.
struct Layout {
    bool found = false;
    std::vector<LayoutRow> rows;
};

Layout readLayout() {
    std::istringstream page(readFile(kSource / kPage));
    static const std::regex folder(R"(^`((core/[A-Za-z0-9_.-]+|plugins)/[A-Za-z0-9_.-]+)/?`$)");
    Layout layout;
    bool inside = false;
    int number = 0;
    for (std::string line; std::getline(page, line);) {
        ++number;
        if (line.rfind("## ", 0) == 0) {
            inside = line.find(kLayoutHeading) != std::string::npos;
            layout.found = layout.found || inside;
            continue;
        }
        if (!inside) continue;
        const auto row = cells(line);
        std::smatch m;
        if (!row.empty() && std::regex_match(row[0], m, folder)) layout.rows.push_back({m[1], row, number});
    }
    return layout;
}

// The folders under `root` that have a CMakeLists.txt: what the build adds.
std::set<std::string> treeFolders(const std::string& root) {
    std::set<std::string> out;
    for (const auto& entry : fs::directory_iterator(kSource / root)) {
        if (entry.is_directory() && fs::exists(entry.path() / "CMakeLists.txt")) {
            out.insert(root + "/" + entry.path().filename().string());
        }
    }
    return out;
}

// The library folders of core/: core/<subsystem>/<library>.
std::set<std::string> coreLibraryFolders() {
    std::set<std::string> out;
    for (const auto& group : treeFolders("core")) {
        for (const auto& library : treeFolders(group)) out.insert(library);
    }
    return out;
}

std::string join(const std::set<std::string>& items) {
    std::string s;
    for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
    return s.empty() ? "(none)" : s;
}

std::set<std::string> minus(const std::set<std::string>& a, const std::set<std::string>& b) {
    std::set<std::string> out;
    for (const auto& x : a) {
        if (!b.count(x)) out.insert(x);
    }
    return out;
}

// Every match of `pattern`'s first group in the files of `folder` whose names end in one of `exts`.
std::set<std::string> grepFolder(const fs::path& folder, const std::regex& pattern, const std::vector<std::string>& exts) {
    std::set<std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = entry.path().filename().string();
        bool wanted = false;
        for (const auto& e : exts) wanted = wanted || (name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0);
        if (!wanted) continue;
        const std::string text = readFile(entry.path());
        for (std::sregex_iterator it(text.begin(), text.end(), pattern), end; it != end; ++it) out.insert((*it)[1]);
    }
    return out;
}

TEST(ArchitectureDoc, LayoutListsEveryCoreLibraryAndPluginOfTheTree) {
    const Layout layout = readLayout();
    ASSERT_TRUE(layout.found) << kPage << " has no section headed \"## ... " << kLayoutHeading << "\"";

    std::set<std::string> documented;
    std::set<std::string> repeated;
    for (const auto& row : layout.rows) {
        if (!documented.insert(row.folder).second) repeated.insert(row.folder + " (line " + std::to_string(row.line) + ")");
    }
    EXPECT_TRUE(repeated.empty()) << kPage << " lists these folders twice: " << join(repeated);

    std::set<std::string> tree = coreLibraryFolders();
    for (const auto& p : treeFolders("plugins")) tree.insert(p);
    ASSERT_FALSE(tree.empty()) << "no folder with a CMakeLists.txt under " << (kSource / "core").string();

    const auto missing = minus(tree, documented);
    const auto extra = minus(documented, tree);
    EXPECT_TRUE(missing.empty()) << "in the tree but missing from " << kPage << " (" << kLayoutHeading
                                 << "): " << join(missing);
    EXPECT_TRUE(extra.empty()) << "in " << kPage << " (" << kLayoutHeading
                               << ") but not in the tree (no such folder with a CMakeLists.txt): " << join(extra);
}

TEST(ArchitectureDoc, EachCoreRowNamesTheLibrariesItsFolderBuilds) {
    static const std::regex library(R"(add_library\((trident_[A-Za-z0-9_]+)\s+(SHARED|STATIC))");
    for (const auto& row : readLayout().rows) {
        if (row.folder.rfind("core/", 0) != 0 || !fs::exists(kSource / row.folder / "CMakeLists.txt")) continue;
        ASSERT_GE(row.cells.size(), 2u) << kPage << ":" << row.line << ": no library column";
        const auto built = grepFolder(kSource / row.folder, library, {"CMakeLists.txt"});
        std::set<std::string> named;
        for (const auto& s : codeSpans(row.cells[1])) {
            if (s.rfind("trident_", 0) == 0) named.insert(s);
        }
        EXPECT_EQ(named, built) << kPage << ":" << row.line << ": " << row.folder << " builds " << join(built)
                                << "; the row names " << join(named);
    }
}

TEST(ArchitectureDoc, EachPluginRowNamesTheKindsItsDescriptorFills) {
    static const std::regex factory(R"(factories\.([a-z_]+)\s*=)");
    for (const auto& row : readLayout().rows) {
        if (row.folder.rfind("plugins/", 0) != 0 || !fs::exists(kSource / row.folder / "CMakeLists.txt")) continue;
        ASSERT_GE(row.cells.size(), 2u) << kPage << ":" << row.line << ": no kinds column";
        const auto filled = grepFolder(kSource / row.folder, factory, {".cpp", ".hpp"});
        const auto named = codeSpans(row.cells[1]);
        EXPECT_EQ(named, filled) << kPage << ":" << row.line << ": " << row.folder << " fills " << join(filled)
                                 << "; the row names " << join(named);
    }
}

TEST(CoreLayout, CoreIsGroupedBySubsystemWithOneLibraryFolderEach) {
    for (const auto& entry : fs::directory_iterator(kSource / "core")) {
        if (!entry.is_directory()) continue;
        const std::string group = "core/" + entry.path().filename().string();
        EXPECT_TRUE(fs::exists(entry.path() / "CMakeLists.txt")) << group << " has no CMakeLists.txt";
        EXPECT_FALSE(fs::exists(entry.path() / "include") || fs::exists(entry.path() / "src"))
            << group << " is a subsystem folder: its libraries go in " << group << "/<library>/";
        EXPECT_FALSE(treeFolders(group).empty()) << group << " holds no library folder";
    }
}

TEST(CoreLayout, PublicHeadersSitInTheirLibrarysFolderAndNamespace) {
    static const std::regex opened(R"(^namespace (trident(::[A-Za-z0-9_]+)*) \{)", std::regex::ECMAScript | std::regex::multiline);
    const auto libraries = coreLibraryFolders();
    ASSERT_FALSE(libraries.empty());
    for (const auto& folder : libraries) {
        const std::string library = fs::path(folder).filename().string();
        const fs::path include = kSource / folder / "include" / "trident";
        ASSERT_TRUE(fs::is_directory(include / library)) << folder << " has no include/trident/" << library << "/";
        for (const auto& entry : fs::directory_iterator(include)) {
            EXPECT_EQ(entry.path().filename().string(), library)
                << folder << ": public headers belong in include/trident/" << library << "/, not "
                << entry.path().filename().string();
        }
        for (const auto& entry : fs::recursive_directory_iterator(include / library)) {
            if (!entry.is_regular_file() || entry.path().extension() != ".hpp") continue;
            const std::string text = readFile(entry.path());
            std::set<std::string> namespaces;  // the trident namespaces the header opens
            for (std::sregex_iterator it(text.begin(), text.end(), opened), end; it != end; ++it) {
                namespaces.insert((*it)[1]);
            }
            if (namespaces.empty()) continue;  // an umbrella header that only includes others
            const std::string own = "trident::" + library;
            bool declaresOwn = false;
            for (const auto& n : namespaces) declaresOwn = declaresOwn || n == own || n.rfind(own + "::", 0) == 0;
            EXPECT_TRUE(declaresOwn) << fs::relative(entry.path(), kSource).string() << " declares "
                                     << join(namespaces) << ", not " << own;
        }
    }
}

// The first "SDK <x.y.z>, plugin ABI <n>" (or "SDK <x.y.z> and plugin ABI <n>") of a page.
void expectVersions(const std::string& page) {
    const std::string text = readFile(kSource / page);
    static const std::regex versions(R"(SDK ([0-9]+\.[0-9]+\.[0-9]+)(,| and) plugin ABI ([0-9]+))");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, versions)) << page << " does not say which SDK and plugin ABI it describes";
    EXPECT_EQ(m[1].str(), trident::kSdkVersion) << page << " describes SDK " << m[1] << "; sdk/version.hpp has "
                                                << trident::kSdkVersion;
    EXPECT_EQ(m[3].str(), std::to_string(trident::kPluginAbiVersion))
        << page << " describes plugin ABI " << m[3] << "; sdk/version.hpp has " << trident::kPluginAbiVersion;
}

TEST(ArchitectureDoc, NamesTheSdkVersionAndPluginAbiOfTheCode) { expectVersions(kPage); }

TEST(PluginGuide, NamesTheSdkVersionAndPluginAbiOfTheCode) { expectVersions("docs/plugin-guide.md"); }

}  // namespace
