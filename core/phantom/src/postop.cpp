#include "trident/phantom/postop.hpp"
