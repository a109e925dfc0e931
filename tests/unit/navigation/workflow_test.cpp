#include <gtest/gtest.h>

#include <fstream>

#include "trident/navigation/workflow.hpp"

using namespace trident;
using namespace trident::navigation;

namespace {

std::filesystem::path freshCase(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / ("trident_case_" + std::to_string(::getpid())) / name;
    std::filesystem::remove_all(dir);
    return dir;
}

}  // namespace

TEST(Workflow, RefusesAStepBeforeItsPrerequisites) {
    auto w = CaseWorkflow::open(freshCase("order"));
    EXPECT_EQ(w.next(), Step::LOAD_IMAGE);
    try {
        w.complete(Step::NAVIGATE, {{"x", 1}});
        FAIL() << "navigate was accepted first";
    } catch (const WorkflowRefused& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("plan"), std::string::npos) << m;
        EXPECT_NE(m.find("register"), std::string::npos) << m;
    }
    EXPECT_EQ(w.missing(Step::REGISTER), (std::vector<Step>{Step::LOAD_IMAGE, Step::CALIBRATE_INSTRUMENT}));
}

TEST(Workflow, ACaseIsSavedAndReopened) {
    const auto dir = freshCase("reopen");
    {
        auto w = CaseWorkflow::open(dir);
        w.complete(Step::LOAD_IMAGE, {{"series_uid", "1.2.3"}});
        w.complete(Step::PLAN, {{"implant", "I41x10"}});
        w.complete(Step::CALIBRATE_INSTRUMENT, {{"tip_mm", {1, 2, 3}}});
    }
    auto w = CaseWorkflow::open(dir);
    EXPECT_TRUE(w.done(Step::PLAN));
    EXPECT_FALSE(w.done(Step::REGISTER));
    EXPECT_EQ(w.next(), Step::REGISTER);
    EXPECT_EQ(w.result(Step::LOAD_IMAGE)["series_uid"], "1.2.3");
    EXPECT_EQ(w.available(), (std::vector<Step>{Step::REGISTER}));
}

TEST(Workflow, RedoingAStepInvalidatesItsDependants) {
    auto w = CaseWorkflow::open(freshCase("redo"));
    for (Step s : kAllSteps) w.complete(s, {{"step", toString(s)}});
    EXPECT_FALSE(w.next());
    w.complete(Step::LOAD_IMAGE, {{"series_uid", "another"}});
    EXPECT_TRUE(w.done(Step::CALIBRATE_INSTRUMENT));  // independent of the image
    for (Step s : {Step::PLAN, Step::REGISTER, Step::NAVIGATE, Step::VERIFY}) EXPECT_FALSE(w.done(s)) << toString(s);
    EXPECT_TRUE(std::filesystem::exists(w.folder() / "plan.stale.json"));
    EXPECT_THROW(w.result(Step::PLAN), WorkflowRefused);
}

TEST(Workflow, ACorruptCaseFileIsAClearError) {
    const auto dir = freshCase("corrupt");
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "case.json") << R"({"done": ["load_image", "teleport"]})";
    try {
        CaseWorkflow::open(dir);
        FAIL();
    } catch (const ConfigError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("case.json"), std::string::npos) << m;
        EXPECT_TRUE(m.find("teleport") != std::string::npos || m.find("load_image.json") != std::string::npos) << m;
    }
}
