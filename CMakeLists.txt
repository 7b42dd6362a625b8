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
  OpenEXR::OpenEXR PkgConfig::STB)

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
    RELIEF_SHARED_TESTDATA="${CMAKE_SOURCE_DIR}/../shared/testdata"
    RELIEF_CLI_PATH="$<TARGET_FILE:relief>")
  add_dependencies(${test_name} relief)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
endforeach()

file(GLOB RELIEF_BENCH CONFIGURE_DEPENDS bench/*.cpp)
if(RELIEF_BENCH)
  add_executable(relief_bench ${RELIEF_BENCH})
  target_link_libraries(relief_bench PRIVATE relief_lib benchmark::benchmark)
endif()
