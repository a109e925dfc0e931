#pragma once
// Assertions on message text, with both strings in the failure.
#include <gtest/gtest.h>

#include <string>

namespace trident::test {

inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

}  // namespace trident::test
