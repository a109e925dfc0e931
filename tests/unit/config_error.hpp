#pragma once
// The message of a ConfigError, for tests that check that bad input names its file and field.
#include <string>
#include <utility>

#include "trident/sdk/errors.hpp"

namespace trident::test {

// What `f` throws as a ConfigError; "<no error>" when it throws none (any other exception propagates).
template <class F>
std::string errorOf(F&& f) {
    try {
        std::forward<F>(f)();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "<no error>";
}

}  // namespace trident::test
