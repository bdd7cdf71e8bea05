# Benchmark programs (Google Benchmark, and one plain probe of the machine). Timing lives only here, never
# in ctest (STYLE.md, "Tests").
add_executable(bench_settling bench_settling.cpp)
target_link_libraries(bench_settling PRIVATE orebreak_lib benchmark::benchmark)

add_executable(bench_bonds bench_bonds.cpp)
target_link_libraries(bench_bonds PRIVATE orebreak_lib benchmark::benchmark)

add_executable(bench_specimen bench_specimen.cpp)
target_link_libraries(bench_specimen PRIVATE orebreak_lib benchmark::benchmark)

add_executable(bench_peer bench_peer.cpp)
find_package(Threads REQUIRED)
target_link_libraries(bench_peer PRIVATE orebreak_lib benchmark::benchmark Threads::Threads)
target_compile_definitions(bench_peer PRIVATE OREBREAK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# What the machine's interruptions cost a team that meets once per step (docs/performance.md).
add_executable(bench_interruptions bench_interruptions.cpp)
target_link_libraries(bench_interruptions PRIVATE Threads::Threads)

# Benchmarks build values with designated initialisers and rely on the defaults.
foreach(b bench_settling bench_bonds bench_specimen bench_peer)
  target_compile_options(${b} PRIVATE -Wno-missing-field-initializers)
endforeach()
