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
# relief view's HTTP server (Debian's libcpp-httplib-dev: the compiled library and its header).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# Compressed glTF (README "What is read"): KHR_draco_mesh_compression through libdraco (CMake config,
# target draco::draco), EXT_meshopt_compression through libmeshoptimizer (CMake config), EXT_texture_webp
# through libwebp (pkg-config only).
find_package(draco CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

file(GLOB_RECURSE RELIEF_SOURCES CONFIGURE_DEPENDS src/relief/*.cpp)
list(FILTER RELIEF_SOURCES EXCLUDE REGEX "src/relief/cli/main\\.cpp$")
# relief view's page (src/relief/tools/view/web/) embedded as bytes in a generated source, rebuilt
# whenever a file there changes (tools/view/web_assets.h).
file(GLOB RELIEF_WEB_FILES CONFIGURE_DEPENDS src/relief/tools/view/web/*.html src/relief/tools/view/web/*.js
  src/relief/tools/view/web/*.css)
set(RELIEF_WEB_CPP ${CMAKE_BINARY_DIR}/generated/web_assets_data.cpp)
add_custom_command(OUTPUT ${RELIEF_WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${RELIEF_WEB_CPP} -DWEB_DIR=${CMAKE_SOURCE_DIR}/src/relief/tools/view/web
    -P ${CMAKE_SOURCE_DIR}/cmake/embed_web_assets.cmake
  DEPENDS ${RELIEF_WEB_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_web_assets.cmake
  COMMENT "Embedding relief view's page" VERBATIM)
add_custom_target(relief_web_assets DEPENDS ${RELIEF_WEB_CPP})
list(APPEND RELIEF_SOURCES ${RELIEF_WEB_CPP})
add_library(relief_lib STATIC ${RELIEF_SOURCES})
add_dependencies(relief_lib relief_web_assets)
# MikkTSpace must match the reference bit for bit: plain binary32, no FMA contraction.
set_source_files_properties(src/relief/mesh/mikktspace.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
# Position-independent so the Python module (a shared object) can link it.
set_target_properties(relief_lib PROPERTIES OUTPUT_NAME relief POSITION_INDEPENDENT_CODE ON)
target_include_directories(relief_lib PUBLIC src)
# -fno-math-errno: sqrt and friends never set errno (relief never reads it), so sqrt is the bare
# instruction instead of one plus a guarded library call; results are unchanged (IEEE sqrt is
# correctly rounded either way).
target_compile_options(relief_lib PRIVATE -Wall -Wextra -Wno-missing-field-initializers -fno-math-errno)
# libpng: 16-bit PNG output (write_png16; stb_image_write has none).
find_package(PNG REQUIRED)
target_link_libraries(relief_lib PUBLIC embree TBB::tbb tinygltf tinyobjloader::tinyobjloader
  OpenEXR::OpenEXR PkgConfig::STB PkgConfig::TURBOJPEG PNG::PNG PkgConfig::HTTPLIB draco::draco meshoptimizer::meshoptimizer PkgConfig::WEBP)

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

# Compressed glTF variants of the Khronos models, made at test time by gltfpack, draco_transcoder and cwebp.
target_sources(gltf_decoders_test PRIVATE tests/gltf_variants.cpp)
target_sources(khronos_render_test PRIVATE tests/gltf_variants.cpp)
target_sources(instancing_test PRIVATE tests/gltf_variants.cpp)

# numeric_flags_test reads README.md's flag table (its "valid values" must be the table's).
target_compile_definitions(numeric_flags_test PRIVATE RELIEF_README="${CMAKE_SOURCE_DIR}/README.md")

# Render parts: the merge-vs-single bound check, in render_parts_test and in the Slurm test's
# checker (tests/slurm/slurm_test.sh runs relief_merge_check).
target_sources(render_parts_test PRIVATE tests/merge_bound.cpp)
add_executable(relief_merge_check tests/slurm/merge_check.cpp tests/merge_bound.cpp)
target_include_directories(relief_merge_check PRIVATE tests)
target_link_libraries(relief_merge_check PRIVATE relief_lib)


# The Python module `relief` (README.md, "Python"): built when pybind11 and the Python development
# files are found. Not in the sanitizer build: an ASan-instrumented module cannot load into a plain
# interpreter. Debian's interpreter by default (pyenv's python3 comes first on PATH here); override
# with -DPython3_EXECUTABLE=... .
option(RELIEF_REQUIRE_PYTHON "fail the configure when the Python module cannot be built (the test command sets it)" OFF)
if(NOT RELIEF_SANITIZE)
  if(EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    file(GLOB RELIEF_PYTHON_SOURCES CONFIGURE_DEPENDS python/*.cpp)
    # NO_EXTRAS: no LTO and no stripping, so the module links in seconds like the executables.
    pybind11_add_module(relief_python MODULE NO_EXTRAS ${RELIEF_PYTHON_SOURCES})
    set_target_properties(relief_python PROPERTIES OUTPUT_NAME relief
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
    target_compile_options(relief_python PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
    target_link_libraries(relief_python PRIVATE relief_lib)
    add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
      ${CMAKE_SOURCE_DIR}/python/tests)
    set_tests_properties(python_tests PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RELIEF_CLI=$<TARGET_FILE:relief>;RELIEF_TEST_DATA=${CMAKE_SOURCE_DIR}/tests/data"
      TIMEOUT 120)
    # relief view's page in Debian's headless chromium (python3-selenium, chromium-driver): starts
    # `relief view` on 127.0.0.1, drives the page and checks it against relief render (reads EXRs with
    # the module above). Writes the screenshot of the page that README.md shows (docs/view_screenshot.png
    # is a copy of one). Debian's interpreter, where selenium is.
    add_test(NAME browser_tests COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
      ${CMAKE_SOURCE_DIR}/tests/browser)
    set_tests_properties(browser_tests PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RELIEF_CLI=$<TARGET_FILE:relief>;RELIEF_TEST_DATA=${CMAKE_SOURCE_DIR}/tests/data;RELIEF_VIEW_SCREENSHOT=${CMAKE_BINARY_DIR}/view_screenshot.png"
      TIMEOUT 300 RUN_SERIAL TRUE)
  elseif(RELIEF_REQUIRE_PYTHON)
    message(FATAL_ERROR "relief: RELIEF_REQUIRE_PYTHON is set but pybind11 or the Python3 development files were not found")
  else()
    message(STATUS "relief: pybind11 or Python3 development files not found: no Python module")
  endif()
endif()

# The benchmarks (bench/, `relief_bench`); the test command leaves them out of the sanitizer build.
option(RELIEF_BUILD_BENCH "build relief_bench" ON)
file(GLOB RELIEF_BENCH CONFIGURE_DEPENDS bench/*.cpp)
if(RELIEF_BENCH AND RELIEF_BUILD_BENCH)
  add_executable(relief_bench ${RELIEF_BENCH})
  target_link_libraries(relief_bench PRIVATE relief_lib benchmark::benchmark)
  # --part scale runs bench/cycles_compare.py in Blender beside relief.
  target_compile_definitions(relief_bench PRIVATE RELIEF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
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
  # (libdraco, libmeshoptimizer and libwebp are the system's, not instrumented: the fuzzer reaches them
  # through relief's checks and sees the coverage of relief's side only.)
  target_link_libraries(relief_fuzz_lib PUBLIC embree TBB::tbb OpenEXR::OpenEXR PkgConfig::TURBOJPEG
    PNG::PNG PkgConfig::HTTPLIB draco::draco meshoptimizer::meshoptimizer PkgConfig::WEBP)
  add_dependencies(relief_fuzz_lib relief_web_assets)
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
