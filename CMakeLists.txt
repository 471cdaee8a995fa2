cmake_minimum_required(VERSION 3.25)
project(metamorph VERSION 0.1.0 LANGUAGES CXX)

# Build layout (design card): engine/ (mesh model + pipeline stages), kernels/ (hot loops, serial and
# parallel side by side), cli/ (the metamorph command), tests/ (GoogleTest via CTest), bench/ (Google Benchmark).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MM_TSAN "Build with ThreadSanitizer" OFF)
option(MM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer, assertions on" OFF)
option(MM_FUZZ "Build the libFuzzer targets fuzz_* (clang; tests/fuzz) with ASan and UBSan" OFF)
option(MM_BUILD_BENCH "Build the Google Benchmark targets" ON)
add_compile_options(-Wall -Wextra)
if(MM_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()
if(MM_SANITIZE OR MM_FUZZ)
  # Every report is fatal; the engine's asserts (kernel preconditions) are compiled in. Left out: ASan's
  # use-after-scope poisoning of stack temporaries, UBSan's alignment check and Eigen's own asserts, which
  # made Eigen's small fixed-size arithmetic 7 times slower than with them off (README, scripts/sanitize).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-sanitize=alignment
                      -fno-sanitize-address-use-after-scope -fno-omit-frame-pointer -g -UNDEBUG -DEIGEN_NO_DEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer in everything the targets reach
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
# SuiteSparse's CHOLMOD (Debian libsuitesparse-dev ships no CMake package): the rigid interpolation's factor.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(cholmod INTERFACE)
target_include_directories(cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(cholmod INTERFACE ${CHOLMOD_LIBRARY})
find_package(TinyGLTF REQUIRED)      # the morph as glTF (engine/gltf)
find_package(meshoptimizer REQUIRED) # glTF quantization; speed yardstick of the simplification benchmark
find_package(LibArchive REQUIRED)    # the workbench's zip of the OBJ frames
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # metamorph serve (its defines set the ABI)
if(MM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Where the shared model corpus lives (optional; the extended test tier and the benchmarks use it).
set(MM_SHARED_MODELS "${CMAKE_SOURCE_DIR}/../shared/models" CACHE PATH "Shared model corpus")

# One static library per engine module. Each globs engine/<module>/*.cpp and kernels/<prefix>*.cpp.
# mm_add_module(NAME KERNEL_PREFIXES... DEPS ...)
function(mm_add_module name)
  cmake_parse_arguments(M "" "" "KERNELS;DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/${name}/*.cpp)
  foreach(k IN LISTS M_KERNELS)
    file(GLOB ksrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/${k}*.cpp)
    list(APPEND srcs ${ksrcs})
  endforeach()
  if(srcs)
    add_library(mm_${name} STATIC ${srcs})
    set(scope PUBLIC)
  else()  # a module with no sources yet is header-only
    add_library(mm_${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(mm_${name} ${scope} ${CMAKE_SOURCE_DIR})
  target_link_libraries(mm_${name} ${scope} ${M_DEPS})
  target_compile_definitions(mm_${name} ${scope} MM_SHARED_MODELS="${MM_SHARED_MODELS}"
                                                 MM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

mm_add_module(core     KERNELS predicates DEPS Eigen3::Eigen TBB::tbb)
mm_add_module(io       DEPS mm_core)
mm_add_module(check    KERNELS defects tri_tri DEPS mm_core embree nanoflann::nanoflann)
mm_add_module(gen      DEPS mm_core)
mm_add_module(simplify DEPS mm_core)
mm_add_module(sphere   KERNELS flatten split relax DEPS mm_simplify mm_check embree)
mm_add_module(warp     KERNELS rbf DEPS mm_core mm_sphere nanoflann::nanoflann nlohmann_json::nlohmann_json)
mm_add_module(metamesh KERNELS locate arc_trace DEPS mm_core mm_check embree)
mm_add_module(gltf     DEPS mm_core TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
mm_add_module(morph    DEPS mm_io mm_check mm_gen mm_sphere mm_warp mm_metamesh mm_gltf cholmod nlohmann_json::nlohmann_json)
mm_add_module(batch    DEPS mm_morph)
mm_add_module(serve    DEPS mm_morph PkgConfig::HTTPLIB LibArchive::LibArchive)
mm_add_module(render   DEPS mm_core embree)

# The command line tool: the commands (mm_cli) and their stage hook, which does nothing (cli/stage_hook.cpp).
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM cli_srcs ${CMAKE_SOURCE_DIR}/cli/stage_hook.cpp)
add_library(mm_cli OBJECT ${cli_srcs})
target_link_libraries(mm_cli PUBLIC mm_batch mm_serve mm_gen mm_render CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(metamorph ${CMAKE_SOURCE_DIR}/cli/stage_hook.cpp)
target_link_libraries(metamorph PRIVATE mm_cli)
# For the tests only: the same commands with a stage hook that throws mm::InternalError at the stage named
# by METAMORPH_FAULT_STAGE (tests/fault_stage_hook.cpp), so that a test can produce exit status 70.
add_executable(metamorph_fault ${CMAKE_SOURCE_DIR}/tests/fault_stage_hook.cpp)
target_link_libraries(metamorph_fault PRIVATE mm_cli)

# Tests: tests/test_<module>_*.cpp is one executable linked with mm_<module>; *_cli* tests run the binary.
enable_testing()
include(GoogleTest)
file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
foreach(src IN LISTS test_srcs)
  get_filename_component(exe ${src} NAME_WE)
  string(REGEX REPLACE "^test_([a-z]+)_.*$" "\\1" module ${exe})
  add_executable(${exe} ${src})
  target_link_libraries(${exe} PRIVATE mm_${module} mm_gen mm_io mm_check GTest::gtest GTest::gtest_main)
  target_compile_definitions(${exe} PRIVATE MM_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
                                            MM_CLI="$<TARGET_FILE:metamorph>"
                                            MM_CLI_FAULT="$<TARGET_FILE:metamorph_fault>")
  if(exe MATCHES "_cli")  # tests that run the metamorph binary
    add_dependencies(${exe} metamorph metamorph_fault)
  endif()
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()

# CGAL (header-only, Debian libcgal-dev) is the independent oracle of the self-intersection count, in
# that one test only: the engine never uses it.
find_package(CGAL REQUIRED)
target_link_libraries(test_check_intersections_cgal PRIVATE CGAL::CGAL)
# The web tests (Node.js, tests/web/*.test.mjs): the workbench in headless Chromium, the server's refusals,
# the Khronos glTF-Validator on the shared pairs' glb files (skipped without the shared models).
find_program(NODE_EXECUTABLE node REQUIRED)
foreach(name workbench serve_security glb_shared_pairs)
  add_test(NAME web_${name} COMMAND ${NODE_EXECUTABLE} tests/web/${name}.test.mjs WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(web_${name} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
    ENVIRONMENT "MM_CLI=$<TARGET_FILE:metamorph>;MM_SHARED_MODELS=${MM_SHARED_MODELS};MM_ARTIFACTS=${CMAKE_SOURCE_DIR}/bench-results/workbench")
endforeach()

# Benchmarks: bench/bench_<module>_*.cpp, linked like the tests.
if(MM_BUILD_BENCH)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src IN LISTS bench_srcs)
    get_filename_component(exe ${src} NAME_WE)
    string(REGEX REPLACE "^bench_([a-z]+)_.*$" "\\1" module ${exe})
    add_executable(${exe} ${src})
    target_link_libraries(${exe} PRIVATE mm_${module} mm_gen mm_io mm_check benchmark::benchmark)
    target_link_libraries(${exe} PRIVATE meshoptimizer::meshoptimizer)
    target_compile_definitions(${exe} PRIVATE MM_HAVE_MESHOPT=1)
  endforeach()
endif()

# Fuzz targets (scripts/fuzz): tests/fuzz/fuzz_target.cpp once per target, with only the parsers it
# reaches compiled in (not the whole engine, so the fuzz build stays small).
if(MM_FUZZ)
  add_library(mm_fuzz_parsers STATIC
    ${CMAKE_SOURCE_DIR}/engine/io/read_mesh.cpp ${CMAKE_SOURCE_DIR}/engine/io/read_obj.cpp
    ${CMAKE_SOURCE_DIR}/engine/io/read_off.cpp ${CMAKE_SOURCE_DIR}/engine/io/read_ply.cpp
    ${CMAKE_SOURCE_DIR}/engine/io/read_stl.cpp ${CMAKE_SOURCE_DIR}/engine/check/analyze.cpp
    ${CMAKE_SOURCE_DIR}/engine/check/prepare_input.cpp ${CMAKE_SOURCE_DIR}/engine/gen/topology.cpp
    ${CMAKE_SOURCE_DIR}/engine/warp/features.cpp ${CMAKE_SOURCE_DIR}/engine/batch/manifest.cpp
    ${CMAKE_SOURCE_DIR}/engine/morph/options.cpp)
  target_link_libraries(mm_fuzz_parsers PUBLIC mm_core nanoflann::nanoflann nlohmann_json::nlohmann_json)
  foreach(t obj off ply stl features manifest validate)
    add_executable(fuzz_${t} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_target.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE MM_FUZZ_TARGET=${t})
    target_link_libraries(fuzz_${t} PRIVATE mm_fuzz_parsers)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
