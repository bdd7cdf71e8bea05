# The orebreak library: every module except the command-line front end. Sources are listed
# explicitly, grouped by module in dependency order (core <- state <- neighbor <- physics <-
# integrate <- engine <- scenario/analysis <- io <- calibration <- runner).
add_library(orebreak_lib
  core/interrupt.cpp
  state/particle_store.cpp
  state/rigid_bodies.cpp
  state/bond_store.cpp
  neighbor/verlet_list.cpp
  neighbor/verlet_list_state.cpp
  physics/material.cpp
  physics/contact/normal_damping.cpp
  integrate/time_step.cpp
  scenario/impact.cpp
  scenario/bonding.cpp
  scenario/envelope.cpp
  scenario/polyhedron.cpp
  scenario/heterogeneity.cpp
  scenario/packing.cpp
  scenario/specimen.cpp
  scenario/lump_draws.cpp
  scenario/drop_weight.cpp
  scenario/wall_press.cpp
  scenario/platen_test.cpp
  analysis/bond_statistics.cpp
  analysis/fragments.cpp
  analysis/fragment_size.cpp
  analysis/psd.cpp
  analysis/score.cpp
  analysis/replicate_stats.cpp
  analysis/size_selection.cpp
  analysis/breakage_fit.cpp
  analysis/specimen_stats.cpp
  io/config_reader.cpp
  io/csv.cpp
  io/psd_csv.cpp
  io/psd_plot.cpp
  io/drop_weight_summary.cpp
  io/bond_config.cpp
  io/vtk.cpp
  io/specimen_io.cpp
  io/specimen_config.cpp
  io/case_config.cpp
  io/atomic_file.cpp
  io/run_directory.cpp
  io/checkpoint.cpp
  io/impact_output.cpp
  io/sphere_text.cpp
  io/import_config.cpp
  io/platen_test_config.cpp
  io/platen_test_output.cpp
  engine/simulation.cpp
  engine/step_phases.cpp
  engine/checks.cpp
  engine/reference_pass.cpp
  engine/batched/layout.cpp
  engine/batched/pass.cpp
  engine/simulation_state.cpp
  engine/stable_step.cpp
  calibration/executor.cpp
  calibration/evaluation.cpp
  calibration/optimiser.cpp
  calibration/calibrate.cpp
  io/calibration_config.cpp
  io/calibration_output.cpp
  runner/timing_report.cpp
  runner/wall_press_run.cpp
  runner/platen_test_run.cpp
  runner/drop_weight_checkpoints.cpp
  runner/drop_weight_report.cpp
  runner/drop_weight_run.cpp
  runner/run_case.cpp
  runner/specimen_build.cpp
)
target_include_directories(orebreak_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(orebreak_lib PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(orebreak_lib PRIVATE NLopt::nlopt)
# MPI is optional: without it `calibrate` runs serially (calibration/executor.hpp).
if(OREBREAK_MPI)
  target_sources(orebreak_lib PRIVATE calibration/executor_mpi.cpp)
  target_link_libraries(orebreak_lib PRIVATE MPI::MPI_CXX)
  target_compile_definitions(orebreak_lib PRIVATE OREBREAK_HAVE_MPI)
endif()
set_target_properties(orebreak_lib PROPERTIES OUTPUT_NAME orebreak)
# The Python module links the library into a shared object, so its code is position-independent then;
# without interposition of its own functions (-fno-semantic-interposition) the calls inside it are as
# direct as in the executable. Neither changes a floating-point operation.
if(OREBREAK_PYTHON)
  set_target_properties(orebreak_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(orebreak_lib PRIVATE -fno-semantic-interposition)
endif()
# The engine's batch kernels (bond_batch, pair_batch) keep more vectors live than the registers hold. GCC's
# scheduling before register allocation, pressure-aware, spills less there: the bonded peer case runs
# faster, Hertz about the same (docs/performance.md). Scheduling reorders no arithmetic: the results are the
# same bits.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE engine/batched/pass.cpp APPEND PROPERTY COMPILE_OPTIONS -fschedule-insns -fsched-pressure)
endif()
if(OREBREAK_FUZZ)
  set_source_files_properties(io/config_reader.cpp io/csv.cpp io/psd_csv.cpp io/bond_config.cpp
    io/specimen_config.cpp io/case_config.cpp io/run_directory.cpp analysis/psd.cpp analysis/score.cpp
    PROPERTIES COMPILE_OPTIONS "${OREBREAK_FUZZ_FLAGS}")
endif()

# The command-line front end as a library, so tests can run subcommands in-process.
add_library(orebreak_cli cli/cli.cpp cli/command_score.cpp cli/command_specimen.cpp
  cli/command_select_sizes.cpp cli/command_fit_ab.cpp cli/command_calibrate.cpp cli/option_parsing.cpp
  cli/huge_pages.cpp)
target_link_libraries(orebreak_cli PUBLIC orebreak_lib CLI11::CLI11)

add_executable(orebreak cli/main.cpp)
target_link_libraries(orebreak PRIVATE orebreak_cli)
