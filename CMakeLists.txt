cmake_minimum_required(VERSION 3.20)
project(jampack VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 test-compiles its C API

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -march=native: CI and users build from source on the machine that runs the binary.
option(JAMPACK_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(JAMPACK_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# The Python module links the static libraries into a shared object: position-independent code,
# without semantic interposition so that calls within a library still inline as in an executable.
option(JAMPACK_PYTHON "Build the jampack Python module (pybind11) into build/python/" ON)
if(JAMPACK_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost REQUIRED COMPONENTS unit_test_framework)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_library(FFTW3_OMP_LIBRARY NAMES fftw3_omp REQUIRED)

# ---- core: box, particles, q-vector sets, binning, file formats ----
add_library(jampack_core STATIC
  core/box.cpp core/particles.cpp core/qvectors.cpp core/binning.cpp core/provenance.cpp
  core/memory.cpp core/contact_params.cpp core/protocol.cpp core/window_counts.cpp core/rdf.cpp core/sq_fit.cpp sim/spatial_sort.cpp
  core/io/text_reader.cpp core/io/lammps_dump.cpp core/io/lammps_data.cpp core/io/xyz.cpp
  core/io/h5md_read.cpp core/io/h5md_write.cpp core/io/h5md_frames.cpp core/io/hdf5_image.cpp core/io/snapshot_io.cpp core/io/output_files.cpp core/io/run_directory.cpp core/io/lammps_deck.cpp core/io/lammps_pour_deck.cpp
  core/io/isolated_read.cpp)
target_include_directories(jampack_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(jampack_core PUBLIC JAMPACK_VERSION="${PROJECT_VERSION}")
target_link_libraries(jampack_core PUBLIC Eigen3::Eigen fmt::fmt ZLIB::ZLIB ${HDF5_C_LIBRARIES}
  tomlplusplus::tomlplusplus GSL::gsl nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX)

# ---- reference: the definitions (direct sums, all pairs) ----
add_library(jampack_reference STATIC reference/structure_factor.cpp reference/contacts.cpp
  reference/walls.cpp reference/window_counts.cpp reference/rdf.cpp)
target_compile_options(jampack_reference PRIVATE -fno-math-errno)  # inline sincos/round; IEEE results unchanged
target_link_libraries(jampack_reference PUBLIC jampack_core OpenMP::OpenMP_CXX)

# ---- fast: production kernels (NUFFT, cell lists, OpenMP) ----
add_library(jampack_fast STATIC fast/structure_factor.cpp fast/nufft_plan.cpp fast/nufft_sort.cpp
  fast/nufft_spread.cpp fast/nufft_fft.cpp fast/nufft_deconvolve.cpp fast/es_kernel.cpp
  fast/direct_sum.cpp fast/contact_list.cpp fast/contacts.cpp fast/walls.cpp fast/window_counts.cpp fast/cell_grid.cpp fast/rdf.cpp)
# Window counts must be identical integers in both kernels: their pair test (WindowSeparation,
# core/window_counts.hpp) is compiled without FMA contraction in both, so it rounds the same.
set_source_files_properties(fast/window_counts.cpp reference/window_counts.cpp fast/rdf.cpp reference/rdf.cpp PROPERTIES
  COMPILE_OPTIONS -ffp-contract=off)
target_compile_options(jampack_fast PRIVATE -fno-math-errno  # lets sqrt vectorise; IEEE results unchanged
  -Wno-psabi)  # Vec8 (64-byte vectors) returned by internal functions: no ABI crosses a library edge
# The spreader's rows are w doubles (w = 9 at tol 1e-6): GCC's default 256-bit preference on AVX-512
# CPUs splits them 4+4+1; 512-bit vectors take them as 8+1 (faster spreading and spot-check direct
# sums: BENCHMARKS.md). A preference only: CPUs without AVX-512 keep 256-bit code.
if(JAMPACK_NATIVE)
  set_source_files_properties(fast/structure_factor.cpp fast/nufft_plan.cpp fast/nufft_sort.cpp
    fast/nufft_spread.cpp fast/nufft_fft.cpp fast/nufft_deconvolve.cpp fast/direct_sum.cpp
    PROPERTIES COMPILE_OPTIONS
    "$<$<CONFIG:Release>:-mprefer-vector-width=512>")
endif()
# The pair law runs as one `omp simd` loop of selects (fast/contact_law.hpp): GCC vectorises it only
# when it may evaluate both sides of a select, i.e. when divisions and comparisons are not assumed
# to trap. Values are unchanged (IEEE results; only the floating-point exception flags, which
# jampack never reads, may differ).
set(JAMPACK_CONTACT_LAW_FLAGS -fno-trapping-math)
# Hardware gathers were slower than GCC's emulated ones (scalar loads and inserts) for the sliding
# law where measured (BENCHMARKS.md), so GCC is told not to use them.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mtune-ctrl=^use_gather_2parts,^use_gather_4parts,^use_gather" JAMPACK_HAVE_NO_GATHER)
if(JAMPACK_HAVE_NO_GATHER)
  list(APPEND JAMPACK_CONTACT_LAW_FLAGS "-mtune-ctrl=^use_gather_2parts,^use_gather_4parts,^use_gather")
endif()
set_source_files_properties(fast/contacts.cpp PROPERTIES COMPILE_OPTIONS "${JAMPACK_CONTACT_LAW_FLAGS}")
target_link_libraries(jampack_fast PUBLIC jampack_core PkgConfig::FFTW3 ${FFTW3_OMP_LIBRARY}
  GSL::gsl OpenMP::OpenMP_CXX)

# ---- sim: a scene's forces over either kernel family (pairs, walls, gravity) ----
add_library(jampack_sim STATIC sim/scene_forces.cpp sim/kinetic.cpp sim/run.cpp sim/nose_hoover.cpp
  sim/random_start.cpp sim/stages.cpp sim/shear.cpp sim/pour.cpp sim/checkpoint.cpp sim/run_checks.cpp sim/dem_state.cpp
  sim/run_files.cpp sim/case_run.cpp sim/nve.cpp sim/lammps_export.cpp)
target_link_libraries(jampack_sim PUBLIC jampack_reference jampack_fast)

# ---- compare: the gate between the twins ----
add_library(jampack_compare STATIC compare/sq_compare.cpp compare/sq_suite.cpp compare/test_configurations.cpp
  compare/error_sweep.cpp compare/contacts_compare.cpp compare/contact_suite.cpp compare/sq_checked.cpp
  compare/moving_box_compare.cpp compare/coord_compare.cpp compare/case_run_checks.cpp)
target_link_libraries(jampack_compare PUBLIC jampack_sim)

# ---- analysis: the compute objects (structure factor, coordination, g(r)) the CLI and Python share, and the report ----
add_library(jampack_analysis STATIC analysis/structure_factor.cpp analysis/coordination.cpp analysis/coordination_output.cpp analysis/rdf.cpp
  analysis/report_plan.cpp analysis/report_steps.cpp analysis/report_index.cpp)
target_link_libraries(jampack_analysis PUBLIC jampack_compare)

# ---- app: the jampack command line ----
add_executable(jampack app/main.cpp app/cmd_sq.cpp app/cmd_convert.cpp app/cmd_compare.cpp
  app/cmd_forces.cpp app/cmd_nve.cpp app/cmd_run.cpp app/cmd_export.cpp app/cmd_coord.cpp app/cmd_rdf.cpp app/cmd_fit.cpp app/cmd_prepeak.cpp app/cmd_report.cpp app/kernel_options.cpp app/output.cpp)
target_compile_definitions(jampack PRIVATE JAMPACK_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")
target_link_libraries(jampack PRIVATE jampack_analysis CLI11::CLI11)

# ---- python: the jampack module, a second thin client of the same objects ----
if(JAMPACK_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3 (numpy, h5py)")
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(jampack_python MODULE python/module.cpp python/convert.cpp python/analysis_bindings.cpp
    python/run_bindings.cpp)
  set_target_properties(jampack_python PROPERTIES OUTPUT_NAME jampack
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(jampack_python PRIVATE jampack_analysis)
endif()

# ---- tests (Boost.Test, one executable per suite, registered in CTest) ----
enable_testing()
find_program(SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
function(jampack_test name)
  add_executable(${name} tests/${name}.cpp)
  target_link_libraries(${name} PRIVATE jampack_compare Boost::unit_test_framework)
  target_compile_definitions(${name} PRIVATE
    BOOST_TEST_DYN_LINK
    JAMPACK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    JAMPACK_BINARY="$<TARGET_FILE:jampack>"
    JAMPACK_PYTHON="${SYSTEM_PYTHON}")
  add_test(NAME ${name} COMMAND ${name} --log_level=message)
  set_tests_properties(${name} PROPERTIES LABELS "${ARGN}")
endfunction()
jampack_test(test_box unit)
jampack_test(test_io unit)
jampack_test(test_io_malformed unit)
jampack_test(test_xyz unit)
jampack_test(test_structure_factor unit)
jampack_test(test_compare_sq compare)
target_link_libraries(test_compare_sq PRIVATE jampack_analysis)
jampack_test(test_compare_contacts compare)
jampack_test(test_cli unit)
jampack_test(test_contact_params unit)
jampack_test(test_contacts_reference unit)
jampack_test(test_contact_law unit)
jampack_test(test_contact_stability unit)
jampack_test(test_walls unit)
jampack_test(test_lammps_oracle oracle)
jampack_test(test_hardening unit)
jampack_test(test_run oracle)
jampack_test(test_run_outputs unit)
jampack_test(test_run_directory unit)
jampack_test(test_bad_values unit)
jampack_test(test_stop_rule oracle)
jampack_test(test_shear oracle)
jampack_test(test_pour unit)
jampack_test(test_extreme extreme)
jampack_test(test_coord compare)
jampack_test(test_rdf compare)
jampack_test(test_fit unit)
if(JAMPACK_PYTHON)
  # The Python module against the CLI (pytest, Debian's python3-pytest).
  add_test(NAME test_python COMMAND ${SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/python)
  set_tests_properties(test_python PROPERTIES LABELS unit ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;JAMPACK_BINARY=$<TARGET_FILE:jampack>;JAMPACK_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
endif()
jampack_test(test_report unit)
# The layers include one way only (core <- reference, fast <- sim <- compare <- analysis <- app, python).
add_test(NAME test_layers COMMAND ${SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/layers)
set_tests_properties(test_layers PROPERTIES LABELS unit ENVIRONMENT "JAMPACK_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(test_cli jampack)
add_dependencies(test_io jampack)
add_dependencies(test_io_malformed jampack)
add_dependencies(test_hardening jampack)
add_dependencies(test_xyz jampack)
add_dependencies(test_run jampack)
add_dependencies(test_run_outputs jampack)
add_dependencies(test_run_directory jampack)
add_dependencies(test_bad_values jampack)
add_dependencies(test_stop_rule jampack)
add_dependencies(test_extreme jampack)
add_dependencies(test_coord jampack)
add_dependencies(test_rdf jampack)
add_dependencies(test_report jampack)

# ---- benchmarks (not tests: they time, they do not assert) ----
add_executable(make_sq_input compare/bench/make_sq_input.cpp)
target_link_libraries(make_sq_input PRIVATE jampack_compare)
add_executable(bench_spread compare/bench/bench_spread.cpp)
target_link_libraries(bench_spread PRIVATE jampack_compare)
