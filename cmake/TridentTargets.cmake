# Build helpers for Trident's own targets.

# Warnings as errors for our code (third-party headers come in as SYSTEM).
function(trident_own_target target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
    # In a unity build a class in a source's anonymous namespace is "in a header" for GCC's check.
    if(CMAKE_UNITY_BUILD)
        target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
    endif()
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "SHARED_LIBRARY")
        set_target_properties(${target} PROPERTIES
            LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
            INSTALL_RPATH "$ORIGIN")
        install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    endif()
endfunction()

# A Trident plugin: a MODULE named <name>.so in <build>/lib/trident/plugins, installed beside it.
function(trident_add_plugin name)
    add_library(${name} MODULE ${ARGN})
    target_link_libraries(${name} PRIVATE trident_sdk)
    set_target_properties(${name} PROPERTIES
        PREFIX ""
        LIBRARY_OUTPUT_DIRECTORY ${TRIDENT_PLUGIN_OUTPUT_DIR}
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON
        INSTALL_RPATH "$ORIGIN/../..")
    trident_own_target(${name})
    install(TARGETS ${name} LIBRARY DESTINATION ${TRIDENT_PLUGIN_INSTALL_DIR})
    set_property(GLOBAL APPEND PROPERTY TRIDENT_PLUGINS ${name})
endfunction()

# Adds every subfolder of the current source folder that has a CMakeLists.txt (one folder per component),
# in name order, except those listed in EXCEPT and those named in the cache list TRIDENT_EXCLUDE_COMPONENTS
# (a build without some components, e.g. -DTRIDENT_EXCLUDE_COMPONENTS="trident_gui;genicam").
set(TRIDENT_EXCLUDE_COMPONENTS "" CACHE STRING "Component folders (plugins, core, apps, tests) left out of the build")
function(trident_add_component_dirs)
    cmake_parse_arguments(D "" "" "EXCEPT" ${ARGN})
    file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
    list(SORT children)
    foreach(child IN LISTS children)
        if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt AND NOT child IN_LIST D_EXCEPT
           AND NOT child IN_LIST TRIDENT_EXCLUDE_COMPONENTS)
            add_subdirectory(${child})
        endif()
    endforeach()
endfunction()

# Every target defined in `dir` and its subfolders, into `out`.
function(trident_collect_targets dir out)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(sub IN LISTS subdirs)
        trident_collect_targets(${sub} more)
        list(APPEND targets ${more})
    endforeach()
    set(${out} ${targets} PARENT_SCOPE)
endfunction()

# trident_sanitizer_stage: what the sanitizer stage of CI builds (scripts/dev.sh test) before it runs the
# unit, integration and fuzz suites: every library, plugin, the CLI, the fixtures and those suites' tests;
# not the clinical app's Qt widgets and executable, nor the gui and e2e harnesses, which the Release stage
# runs (`ctest --preset asan` after a full build runs them under the sanitizers too).
function(trident_add_sanitizer_stage)
    trident_collect_targets(${PROJECT_SOURCE_DIR} all)
    set(left_out trident_gui_widgets trident_gui gui_app_test experiment_e2e_test soak_driver detection_bench
        trident_sanitizer_stage)
    set(stage "")
    foreach(t IN LISTS all)
        get_target_property(type ${t} TYPE)
        # (CTest's dashboard targets, Experimental and the rest, would run a dashboard)
        if(NOT t IN_LIST left_out AND NOT type STREQUAL "INTERFACE_LIBRARY"
           AND NOT t MATCHES "^(Continuous|Experimental|Nightly)")
            list(APPEND stage ${t})
        endif()
    endforeach()
    add_custom_target(trident_sanitizer_stage)
    add_dependencies(trident_sanitizer_stage ${stage})
endfunction()
