#include <gtest/gtest.h>

#include <algorithm>

#include "scene.hpp"
#include "trident/tool_identification/tool_set_validation.hpp"

using namespace trident;
using namespace trident::tool_identification;
using namespace trident::tool_identification::test;

namespace {

ToolDefinition tool(const std::string& name, std::vector<Eigen::Vector3d> markers) {
    ToolDefinition t;
    t.name = name;
    t.markers = std::move(markers);
    return t;
}

bool hasKind(const std::vector<ValidationIssue>& issues, IssueKind kind, const std::string& name) {
    return std::any_of(issues.begin(), issues.end(), [&](const ValidationIssue& i) {
        return i.kind == kind && (i.tool == name || i.other_tool == name);
    });
}

bool refused(const ToolSetValidation& v, const std::string& name) {
    return std::find(v.refused_tools.begin(), v.refused_tools.end(), name) != v.refused_tools.end();
}

std::string all(const std::vector<ValidationIssue>& issues) {
    std::string s;
    for (const auto& i : issues) s += i.message + "\n";
    return s;
}

}  // namespace

TEST(ValidateToolSet, ShippedToolsPass) {
    const auto v = validateToolSet({handpiece(), reference()}, 0.25);
    EXPECT_TRUE(v.ok) << all(v.reasons);
    EXPECT_DOUBLE_EQ(v.separability_margin_mm, 1.0);
    // The reference's d(0,2) = 71.00 and d(0,3) = 72.03 are only 1.03 mm apart: reported.
    EXPECT_TRUE(hasKind(v.warnings, IssueKind::CLOSE_DISTANCES, "reference")) << all(v.warnings);
    EXPECT_FALSE(hasKind(v.warnings, IssueKind::CLOSE_DISTANCES, "handpiece"));
}

TEST(ValidateToolSet, ReferenceWithHiddenMarkerNearSymmetricAtLargerTolerance) {
    // Margin 1.1 mm > 1.03 mm: with marker 1 hidden, markers 2 and 3 can be swapped.
    const auto v = validateToolSet({reference()}, 0.3);
    EXPECT_TRUE(v.ok) << all(v.reasons);
    ASSERT_TRUE(hasKind(v.warnings, IssueKind::PARTIAL_SYMMETRY, "reference")) << all(v.warnings);
    ValidationOptions strict;
    strict.refuse_partial_ambiguity = true;
    const auto s = validateToolSet({reference()}, 0.3, strict);
    EXPECT_FALSE(s.ok);
    ASSERT_TRUE(hasKind(s.reasons, IssueKind::PARTIAL_SYMMETRY, "reference"));
    EXPECT_NE(s.reasons.front().message.find("(0, 2, 3)"), std::string::npos) << s.reasons.front().message;
    EXPECT_NE(s.reasons.front().message.find("71.00"), std::string::npos);
    EXPECT_NE(s.reasons.front().message.find("72.03"), std::string::npos);
}

TEST(ValidateToolSet, IsoscelesAndEquilateralRefused) {
    const auto iso = tool("iso", {{0, 0, 0}, {60, 0, 0}, {30, 40, 0}});  // d01 = 60, d02 = d12 = 50
    const auto v = validateToolSet({iso}, 0.25);
    EXPECT_FALSE(v.ok);
    ASSERT_TRUE(hasKind(v.reasons, IssueKind::SYMMETRIC, "iso"));
    const std::string msg = v.reasons.front().message;
    EXPECT_NE(msg.find("'iso'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("50.00"), std::string::npos) << msg;
    EXPECT_NE(msg.find("symmetric"), std::string::npos) << msg;

    // Nearly isosceles: 0.6 mm apart is within the margin of 1.0 mm.
    const auto near_iso = tool("near_iso", {{0, 0, 0}, {60, 0, 0}, {30.36, 40, 0}});
    EXPECT_TRUE(hasKind(validateToolSet({near_iso}, 0.25).reasons, IssueKind::SYMMETRIC, "near_iso"));

    const double h = 60.0 * std::sqrt(3.0) / 2.0;
    const auto eq = tool("equilateral", {{0, 0, 0}, {60, 0, 0}, {30, h, 0}});
    EXPECT_TRUE(hasKind(validateToolSet({eq}, 0.25).reasons, IssueKind::SYMMETRIC, "equilateral"));

    const auto square = tool("square", {{0, 0, 0}, {50, 0, 0}, {50, 50, 0}, {0, 50, 0}});
    EXPECT_TRUE(hasKind(validateToolSet({square}, 0.25).reasons, IssueKind::SYMMETRIC, "square"));
    const auto rectangle = tool("rectangle", {{0, 0, 0}, {80, 0, 0}, {80, 50, 0}, {0, 50, 0}});
    EXPECT_TRUE(hasKind(validateToolSet({rectangle}, 0.25).reasons, IssueKind::SYMMETRIC, "rectangle"));
}

TEST(ValidateToolSet, HandpieceSeparabilityLimit) {
    // Its closest distances are 68.01 and 65.19 mm (2.82 mm apart): refused once the margin exceeds that.
    EXPECT_TRUE(validateToolSet({handpiece()}, 1.0).ok);
    const auto v = validateToolSet({handpiece()}, 1.5);
    EXPECT_FALSE(v.ok);
    EXPECT_TRUE(hasKind(v.reasons, IssueKind::SYMMETRIC, "handpiece"));
}

TEST(ValidateToolSet, IdenticalTrianglesAcrossToolsRefused) {
    auto a = handpiece();
    auto b = handpiece();
    b.name = "handpiece_copy";
    // Same triangle in another frame and order: distances are what matters.
    b.markers = {{0, 0, 10}, {0, 55, 10}, {-75, 0, 10}};
    b.markers[2] = b.markers[0] + Eigen::Vector3d(-75.0, 0.0, 0.0);
    b.markers[1] = b.markers[0] + Eigen::Vector3d(-40.0, 55.0, 0.0);
    const auto v = validateToolSet({a, b}, 0.25);
    EXPECT_FALSE(v.ok);
    EXPECT_TRUE(hasKind(v.reasons, IssueKind::CROSS_TOOL, "handpiece"));
    EXPECT_TRUE(refused(v, "handpiece"));
    EXPECT_TRUE(refused(v, "handpiece_copy"));
    bool named = false;
    for (const auto& r : v.reasons)
        named = named || (r.message.find("'handpiece'") != std::string::npos &&
                          r.message.find("'handpiece_copy'") != std::string::npos);
    EXPECT_TRUE(named) << all(v.reasons);
}

TEST(ValidateToolSet, SubTriangleOfAnotherToolRefused) {
    // A 4-marker tool containing the handpiece's triangle: its markers would be taken for the handpiece.
    auto big = tool("big", {{-40, 0, 0}, {35, 0, 0}, {0, 55, 0}, {10, 20, 30}});
    const auto v = validateToolSet({handpiece(), big}, 0.25);
    EXPECT_FALSE(v.ok);
    ASSERT_TRUE(hasKind(v.reasons, IssueKind::CROSS_TOOL, "big")) << all(v.reasons);
    bool found = false;
    for (const auto& r : v.reasons)
        found = found || (r.tool == "big" && r.other_tool == "handpiece" &&
                          r.message.find("markers (0, 1, 2) of tool 'big'") != std::string::npos);
    EXPECT_TRUE(found) << all(v.reasons);
    // A sub-triangle of the reference as a 3-marker tool: the reference with a hidden marker could be it.
    auto tri = tool("tri", {{0, 0, 0}, {52, 0, 0}, {0, 71, 0}});
    const auto w = validateToolSet({reference(), tri}, 0.25);
    EXPECT_FALSE(w.ok);
    EXPECT_TRUE(hasKind(w.reasons, IssueKind::CROSS_TOOL, "tri"));
}

TEST(ValidateToolSet, MalformedDefinitionsRefused) {
    const auto two = tool("two", {{0, 0, 0}, {50, 0, 0}});
    const auto line = tool("line", {{0, 0, 0}, {50, 0, 0}, {80, 0.5, 0}});
    const auto close = tool("close", {{0, 0, 0}, {50, 0, 0}, {20, 60, 0}, {20, 62, 0}});
    auto nan = handpiece();
    nan.name = "nan";
    nan.markers[0].x() = std::nan("");
    auto dup = reference();
    for (const auto& [t, kind] :
         std::vector<std::pair<ToolDefinition, IssueKind>>{{two, IssueKind::INVALID_DEFINITION},
                                                           {line, IssueKind::INVALID_DEFINITION},
                                                           {close, IssueKind::INVALID_DEFINITION},
                                                           {nan, IssueKind::INVALID_DEFINITION}}) {
        const auto v = validateToolSet({t}, 0.25);
        EXPECT_FALSE(v.ok) << t.name;
        EXPECT_TRUE(hasKind(v.reasons, kind, t.name)) << t.name << ": " << all(v.reasons);
    }
    const auto d = validateToolSet({reference(), dup}, 0.25);
    EXPECT_FALSE(d.ok);
    EXPECT_NE(all(d.reasons).find("two tools are named 'reference'"), std::string::npos) << all(d.reasons);
    EXPECT_FALSE(validateToolSet({handpiece()}, -1.0).ok);
}
