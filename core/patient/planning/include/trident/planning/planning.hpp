#pragma once
// Everything of trident_planning.
#include "trident/planning/anatomy.hpp"
#include "trident/planning/geometry.hpp"
#include "trident/planning/implant_library.hpp"
#include "trident/planning/plan.hpp"
#include "trident/planning/plan_file.hpp"
#include "trident/planning/volume_sampling.hpp"
