#pragma once
// Everything of trident_registration.
#include "trident/registration/beads.hpp"
#include "trident/registration/layout.hpp"
#include "trident/registration/paired.hpp"
#include "trident/registration/point_io.hpp"
#include "trident/registration/refusal.hpp"
#include "trident/registration/result_json.hpp"
