#include "cli/cli.hpp"

#include <iostream>

int main(int argc, char** argv) { return ob::run_cli(argc, argv, std::cout, std::cerr); }
