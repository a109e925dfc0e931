#pragma once
// The refusal a calibration call throws; fails the test when it throws nothing.
#include <gtest/gtest.h>

#include "trident/instrument_calibration/refusal.hpp"

namespace trident::test {

template <class F>
instrument_calibration::CalibrationRefused refusalOf(F&& f) {
    try {
        f();
    } catch (const instrument_calibration::CalibrationRefused& e) {
        return e;
    }
    ADD_FAILURE() << "expected a CalibrationRefused";
    return instrument_calibration::CalibrationRefused(instrument_calibration::RefusalReason::INVALID_INPUT, "none");
}

}  // namespace trident::test
