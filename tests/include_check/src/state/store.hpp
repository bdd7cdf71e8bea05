#pragma once
// A state header that includes core, below it, and a file of no module: both allowed.
#include "core/upward.hpp"
#include "nowhere/else.hpp"
