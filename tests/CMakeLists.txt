find_package(GTest REQUIRED)
include(GoogleTest)

# trident_add_test(<name> LABEL <label> SOURCES <files>... [LIBS <targets>...] [PROPERTIES <ctest properties>...])
# TRIDENT_UNDER_SANITIZERS is defined in sanitizer builds (tests too slow there skip with a message).
function(trident_add_test name)
    cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS;PROPERTIES" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
    target_compile_definitions(${name} PRIVATE
        TRIDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        TRIDENT_BINARY_DIR="${PROJECT_BINARY_DIR}"
        TRIDENT_DATA_DIR="${TRIDENT_DATA_DIR}"
        TRIDENT_FIXTURE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/fixture-plugins"
        TRIDENT_PLUGIN_DIR="${TRIDENT_PLUGIN_OUTPUT_DIR}"
        TRIDENT_BIN="$<TARGET_FILE:trident>")
    # The test code itself is built lightly: -O1, and in sanitizer builds not instrumented. The libraries,
    # plugins and apps it exercises keep the build's flags (and its sanitizers); the executable links the
    # sanitizer runtime. This keeps test compilation, most of the build, to about a third under ASan+UBSan.
    target_compile_options(${name} PRIVATE -O1)
    if(TRIDENT_SANITIZERS)
        target_compile_definitions(${name} PRIVATE TRIDENT_UNDER_SANITIZERS)
        target_compile_options(${name} PRIVATE -fno-sanitize=all)
    endif()
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
    trident_own_target(${name})
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${T_LABEL} ${T_PROPERTIES})
endfunction()

add_subdirectory(fixtures/plugins)
# The clock-jump shim (LD_PRELOAD): uninstrumented, so that it can come first in any process.
add_library(clock_jump MODULE fixtures/clock_jump/clock_jump.cpp)
target_link_libraries(clock_jump PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(clock_jump PRIVATE -fno-sanitize=all)
target_link_options(clock_jump PRIVATE -fno-sanitize=all)
set_target_properties(clock_jump PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/shims)
trident_own_target(clock_jump)
# unit, integration, e2e, and any further suite folder (gui, fuzz) with a CMakeLists.txt.
trident_add_component_dirs(EXCEPT fixtures)
