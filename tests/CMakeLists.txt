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
    if(TRIDENT_SANITIZERS)
        target_compile_definitions(${name} PRIVATE TRIDENT_UNDER_SANITIZERS)
    endif()
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
    trident_own_target(${name})
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${T_LABEL} ${T_PROPERTIES})
endfunction()

add_subdirectory(fixtures/plugins)
# unit, integration, e2e, and any further suite folder (gui, fuzz) with a CMakeLists.txt.
trident_add_component_dirs(EXCEPT fixtures)
