#include <gtest/gtest.h>

#include "trident/sdk/status.hpp"

using namespace trident;

TEST(Status, ToolStatusNamesRoundTrip) {
    for (auto s : kAllToolStatuses) EXPECT_EQ(toolStatusFromString(toString(s)), s);
    EXPECT_FALSE(toolStatusFromString("ok").has_value());
    EXPECT_EQ(toString(ToolStatus::PARTIALLY_VISIBLE), "PARTIALLY_VISIBLE");
}

TEST(Status, CameraStatusNamesRoundTrip) {
    for (auto s : kAllCameraStatuses) EXPECT_EQ(cameraStatusFromString(toString(s)), s);
    EXPECT_FALSE(cameraStatusFromString("LOST").has_value());
}

TEST(Status, OnlyOkPartialAndDegradedAreUsable) {
    int usable = 0;
    for (auto s : kAllToolStatuses) usable += isUsable(s) ? 1 : 0;
    EXPECT_EQ(usable, 3);
    EXPECT_FALSE(isUsable(ToolStatus::STALE));
    EXPECT_FALSE(isUsable(ToolStatus::AMBIGUOUS));
    EXPECT_FALSE(isUsable(ToolStatus::BAD_FIT));
    EXPECT_TRUE(isUsable(ToolStatus::DEGRADED));
}
