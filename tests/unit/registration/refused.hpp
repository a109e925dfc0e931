#pragma once
// The refusal a registration call throws; fails the test when it throws nothing.
#include <gtest/gtest.h>

#include "trident/registration/refusal.hpp"

namespace trident::test {

template <class F>
registration::RegistrationRefused refusalOf(F&& f) {
    try {
        f();
    } catch (const registration::RegistrationRefused& e) {
        return e;
    }
    ADD_FAILURE() << "expected a RegistrationRefused";
    return registration::RegistrationRefused(registration::RefusalReason::INVALID_INPUT, "none");
}

}  // namespace trident::test
