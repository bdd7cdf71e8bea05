#pragma once
// A core header that includes a module above core: tools/check_includes.sh must name this line (3).
#include "state/store.hpp"
