#pragma once
// The orebreak command line. run_cli() is the whole program (main() only forwards to it), so tests
// can drive every subcommand in-process and check exit codes and messages.
#include <iosfwd>

namespace ob {

int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace ob
