# libFuzzer harnesses for jampack's readers (RELIABILITY.md, "Fuzzing"). A project of its own, built
# with clang (libFuzzer) by tools/fuzz.sh:
#   CC=clang-14 CXX=clang++-14 cmake -S tests/fuzz -B build-fuzz && cmake --build build-fuzz -j2
# The reader sources (the file list of jampack_core in the top-level CMakeLists.txt) are compiled
# here with coverage instrumentation, ASan and UBSan; the dependencies are the system's.
cmake_minimum_required(VERSION 3.20)
project(jampack_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): CXX=clang++-14 CC=clang-14")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_BUILD_TYPE "" CACHE STRING "" FORCE)  # only the flags below

get_filename_component(JAMPACK_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(GSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# UBSan findings abort (-fno-sanitize-recover) so that libFuzzer records them as crashes.
set(JAMPACK_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all)
set(JAMPACK_FUZZ_COMPILE -g -O1 -fno-omit-frame-pointer ${JAMPACK_FUZZ_SANITIZE})

# The sources of jampack_core, taken from the top-level CMakeLists.txt so that the list stays the
# library's own.
file(READ "${JAMPACK_ROOT}/CMakeLists.txt" JAMPACK_TOP)
string(REGEX MATCH "add_library\\(jampack_core STATIC([^)]*)\\)" JAMPACK_CORE_DECL "${JAMPACK_TOP}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "no add_library(jampack_core STATIC ...) in ${JAMPACK_ROOT}/CMakeLists.txt")
endif()
string(REGEX REPLACE "[ \t\r\n]+" ";" JAMPACK_CORE_FILES "${CMAKE_MATCH_1}")
list(FILTER JAMPACK_CORE_FILES INCLUDE REGEX "\\.cpp$")
list(TRANSFORM JAMPACK_CORE_FILES PREPEND "${JAMPACK_ROOT}/")
message(STATUS "jampack_core sources: ${JAMPACK_CORE_FILES}")
add_library(jampack_core_fuzz STATIC ${JAMPACK_CORE_FILES})
target_include_directories(jampack_core_fuzz PUBLIC ${JAMPACK_ROOT} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(jampack_core_fuzz PUBLIC JAMPACK_VERSION="fuzz")
target_compile_options(jampack_core_fuzz PUBLIC ${JAMPACK_FUZZ_COMPILE}
  PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(jampack_core_fuzz PUBLIC ${JAMPACK_FUZZ_SANITIZE})
target_link_libraries(jampack_core_fuzz PUBLIC Eigen3::Eigen fmt::fmt ZLIB::ZLIB ${HDF5_C_LIBRARIES}
  tomlplusplus::tomlplusplus GSL::gsl nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)

foreach(reader dump data xyz h5md case)
  string(TOUPPER ${reader} READER)
  add_executable(fuzz_${reader} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE JAMPACK_FUZZ_${READER})
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${reader} PRIVATE jampack_core_fuzz)
endforeach()

# Writes the seed corpora (tools/fuzz.sh runs it): make_seeds SOURCE_DIR OUT_DIR.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE jampack_core_fuzz)
