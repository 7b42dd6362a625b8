cmake_minimum_required(VERSION 3.25)
project(relief VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# AddressSanitizer + UndefinedBehaviorSanitizer build of the library, CLI and tests (CI runs it).
option(RELIEF_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(RELIEF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

file(GLOB_RECURSE RELIEF_SOURCES CONFIGURE_DEPENDS src/relief/*.cpp)
list(FILTER RELIEF_SOURCES EXCLUDE REGEX "src/relief/cli/main\\.cpp$")
add_library(relief_lib STATIC ${RELIEF_SOURCES})
# MikkTSpace must match the reference bit for bit: plain binary32, no FMA contraction.
set_source_files_properties(src/relief/mesh/mikktspace.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
set_target_properties(relief_lib PROPERTIES OUTPUT_NAME relief)
target_include_directories(relief_lib PUBLIC src)
target_compile_options(relief_lib PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
target_link_libraries(relief_lib PUBLIC embree TBB::tbb tinygltf tinyobjloader::tinyobjloader
  OpenEXR::OpenEXR PkgConfig::STB PkgConfig::TURBOJPEG)

add_executable(relief src/relief/cli/main.cpp)
target_link_libraries(relief PRIVATE relief_lib)

enable_testing()
# One test executable per test file, so each module's tests build and run on their own.
file(GLOB RELIEF_TESTS CONFIGURE_DEPENDS tests/*_test.cpp)
include(GoogleTest)
foreach(test_source ${RELIEF_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source} tests/test_support.cpp)
  target_include_directories(${test_name} PRIVATE tests)
  target_link_libraries(${test_name} PRIVATE relief_lib GTest::gtest GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE
    RELIEF_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    RELIEF_CLI_PATH="$<TARGET_FILE:relief>")
  add_dependencies(${test_name} relief)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
endforeach()

# Render parts: the merge-vs-single bound check, in render_parts_test and in the Slurm test's
# checker (tests/slurm/slurm_test.sh runs relief_merge_check).
target_sources(render_parts_test PRIVATE tests/merge_bound.cpp)
add_executable(relief_merge_check tests/slurm/merge_check.cpp tests/merge_bound.cpp)
target_include_directories(relief_merge_check PRIVATE tests)
target_link_libraries(relief_merge_check PRIVATE relief_lib)

# The texture tests write 16-bit PNGs with libpng (stb_image_write only writes 8-bit).
find_package(PNG REQUIRED)
target_link_libraries(texture_store_test PRIVATE PNG::PNG)

file(GLOB RELIEF_BENCH CONFIGURE_DEPENDS bench/*.cpp)
if(RELIEF_BENCH)
  add_executable(relief_bench ${RELIEF_BENCH})
  target_link_libraries(relief_bench PRIVATE relief_lib benchmark::benchmark)
endif()

# libFuzzer targets (fuzz/README.md): configure with clang and -DRELIEF_FUZZ=ON, or run fuzz/run.
option(RELIEF_FUZZ "build libFuzzer targets (clang)" OFF)
if(RELIEF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RELIEF_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(RELIEF_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  # relief's sources again, instrumented; tinygltf, tinyobjloader and stb_image are compiled in
  # (fuzz/third_party_impl.cpp, AddressSanitizer and coverage only) instead of the system libraries.
  add_library(relief_fuzz_lib STATIC ${RELIEF_SOURCES} fuzz/third_party_impl.cpp)
  set_source_files_properties(fuzz/third_party_impl.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=undefined;-w")
  # (tiny_gltf.h and tiny_obj_loader.h are in the system include folder.)
  target_include_directories(relief_fuzz_lib PUBLIC src)
  target_compile_options(relief_fuzz_lib PRIVATE ${RELIEF_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)
  target_link_options(relief_fuzz_lib PUBLIC -fsanitize=address,undefined)
  target_link_libraries(relief_fuzz_lib PUBLIC embree TBB::tbb OpenEXR::OpenEXR PkgConfig::TURBOJPEG)
  target_include_directories(relief_fuzz_lib PUBLIC ${STB_INCLUDE_DIRS})
  foreach(fuzz_target gltf glb obj image cli_values)
    add_executable(fuzz_${fuzz_target} fuzz/fuzz_${fuzz_target}.cpp)
    target_compile_options(fuzz_${fuzz_target} PRIVATE ${RELIEF_FUZZ_SANITIZERS} -fsanitize=fuzzer)
    target_link_options(fuzz_${fuzz_target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${fuzz_target} PRIVATE relief_fuzz_lib)
  endforeach()
  # Writes the seed corpus: relief_make_corpus DIR  ->  DIR/<target>/seed_*
  add_executable(relief_make_corpus fuzz/make_corpus.cpp)
  target_compile_options(relief_make_corpus PRIVATE ${RELIEF_FUZZ_SANITIZERS})
  target_link_libraries(relief_make_corpus PRIVATE relief_fuzz_lib)
endif()
