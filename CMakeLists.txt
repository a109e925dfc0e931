cmake_minimum_required(VERSION 3.25)
project(Trident VERSION 0.3.0 DESCRIPTION "Trinocular NIR surgical navigation for dental implants"
    LANGUAGES C CXX)  # C: ITK's CMake package probes HDF5 with the C compiler

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Unity builds (8 sources per translation unit): the heavy headers (CLI11, Eigen, OpenCV, ITK, VTK, Qt,
# GoogleTest) are parsed once per batch instead of once per file; about half the cold build on 2 cores.
# -DCMAKE_UNITY_BUILD=OFF builds file by file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
    set(CMAKE_UNITY_BUILD ON)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# One layout for the build tree and every install prefix: bin/, lib/, lib/trident/plugins/.
set(CMAKE_INSTALL_LIBDIR lib CACHE PATH "Library folder (fixed: plugins are found relative to bin/)" FORCE)
include(GNUInstallDirs)
include(CTest)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

set(TRIDENT_SANITIZERS "" CACHE STRING "Comma-separated sanitizers for every target, e.g. address,undefined")
if(TRIDENT_SANITIZERS)
    add_compile_options(-fsanitize=${TRIDENT_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${TRIDENT_SANITIZERS})
endif()
set(TRIDENT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real third-party test data (tests that need it skip with a message where it is absent)")

# Build tree layout (BRIEF section 4): bin/trident, lib/trident/plugins/*.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(TRIDENT_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/trident/plugins)
set(TRIDENT_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/trident/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

include(TridentTargets)

add_subdirectory(sdk)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(apps)
install(DIRECTORY resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/trident)

if(BUILD_TESTING)
    add_subdirectory(tests)
    trident_add_sanitizer_stage()
endif()
