#include "cli/cli.hpp"
#include "cli/huge_pages.hpp"

#include <iostream>

int main(int argc, char** argv) {
    ob::restart_with_huge_pages(argv);  // first: it may start the program again (cli/huge_pages.hpp)
    return ob::run_cli(argc, argv, std::cout, std::cerr);
}
