#include "trident/phantom/trace.hpp"
