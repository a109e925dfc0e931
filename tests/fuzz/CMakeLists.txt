# One fuzz target per reader of untrusted input (docs/fuzzing.md). With TRIDENT_FUZZ (the `fuzz` preset,
# clang) each is a libFuzzer binary and its CTest test fuzzes for a fixed number of runs from the seeds
# and the regressions; otherwise (GCC builds) each is a replay executable that feeds every seed and
# every regression input through the target once. Both are tests with LABEL fuzz.
option(TRIDENT_FUZZ "Build the fuzz targets with libFuzzer (clang, -fsanitize=fuzzer; the fuzz preset)" OFF)
set(TRIDENT_FUZZ_RUNS 4000 CACHE STRING "libFuzzer -runs of each fuzz target's CTest test (TRIDENT_FUZZ)")
if(TRIDENT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRIDENT_FUZZ needs clang (libFuzzer); use the fuzz preset")
endif()

set(FUZZ_SEED_DIR ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(FUZZ_BIN_DIR ${CMAKE_BINARY_DIR}/tests/fuzz/bin)

# Seeds made from the files already in the tree (resources/, tests/data/), the shared data when present
# and pydicom's test files when installed, beside the hand-written ones in corpus/ (make_seeds.py). The
# IGTL messages come from Trident's own encoders (seedgen.cpp).
find_program(TRIDENT_FUZZ_PYTHON NAMES python3 HINTS /usr/bin)
if(TRIDENT_FUZZ_PYTHON)
    set(seed_commands COMMAND ${TRIDENT_FUZZ_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py
        --out ${FUZZ_SEED_DIR} --source ${PROJECT_SOURCE_DIR} "--data=${TRIDENT_DATA_DIR}")
else()
    set(seed_commands "")
    message(STATUS "fuzz: no python3, the seeds are the hand-written corpus/ and seedgen's only")
endif()
# Only igtl_message needs seedgen (and so trident_igt): its seeds have a folder of their own.
set(FUZZ_IGTL_SEED_DIR ${CMAKE_CURRENT_BINARY_DIR}/seeds-igtl)
add_executable(trident_fuzz_seedgen seedgen.cpp)
target_link_libraries(trident_fuzz_seedgen PRIVATE trident_igt)
set_target_properties(trident_fuzz_seedgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FUZZ_BIN_DIR})
trident_own_target(trident_fuzz_seedgen)
add_custom_command(OUTPUT ${FUZZ_IGTL_SEED_DIR}/.stamp
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${FUZZ_IGTL_SEED_DIR}
    COMMAND $<TARGET_FILE:trident_fuzz_seedgen> ${FUZZ_IGTL_SEED_DIR}
    COMMAND ${CMAKE_COMMAND} -E touch ${FUZZ_IGTL_SEED_DIR}/.stamp
    DEPENDS trident_fuzz_seedgen
    COMMENT "OpenIGTLink fuzz seeds in ${FUZZ_IGTL_SEED_DIR}")
add_custom_target(trident_fuzz_igtl_seeds DEPENDS ${FUZZ_IGTL_SEED_DIR}/.stamp)
set(fuzz_names tool_file site_config camera_calibration_json camera_calibration_yaml instrument_file plan_file
    case_file experiment_config pose_text pose_csv point_csv fiducial_layout sequence_mha frame_timing frame_image
    dicom_file dicom_series igtl_message session_log)
set(seed_dirs ${fuzz_names})
list(TRANSFORM seed_dirs PREPEND ${FUZZ_SEED_DIR}/)
file(GLOB_RECURSE corpus_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*)
file(GLOB_RECURSE regression_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/*)
add_custom_command(OUTPUT ${FUZZ_SEED_DIR}/.stamp
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${FUZZ_SEED_DIR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${seed_dirs}
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${FUZZ_SEED_DIR}
    ${seed_commands}
    COMMAND ${CMAKE_COMMAND} -E touch ${FUZZ_SEED_DIR}/.stamp
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py ${corpus_files}
    COMMENT "Fuzz seed corpora in ${FUZZ_SEED_DIR}")
add_custom_target(trident_fuzz_seeds DEPENDS ${FUZZ_SEED_DIR}/.stamp)

# trident_add_fuzz_target(<name> [DICT <file in dict/>] LIBS <libraries>... [SEEDS <target> <folder>])
set(TRIDENT_FUZZ_TARGETS "" CACHE INTERNAL "")
function(trident_add_fuzz_target name)
    cmake_parse_arguments(F "" "DICT" "LIBS;SEEDS" ${ARGN})
    set(exe fuzz_${name})
    if(TRIDENT_FUZZ)
        add_executable(${exe} targets/${name}.cpp)
        target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    else()
        add_executable(${exe} targets/${name}.cpp replay_main.cpp)
    endif()
    target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${exe} PRIVATE TRIDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(${exe} PRIVATE trident_sdk ${F_LIBS})
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FUZZ_BIN_DIR})
    trident_own_target(${exe})
    add_dependencies(${exe} trident_fuzz_seeds)
    if(F_SEEDS)
        list(GET F_SEEDS 0 seed_target)
        list(GET F_SEEDS 1 seed_folder)
        add_dependencies(${exe} ${seed_target})
    endif()
    set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    if(NOT name IN_LIST fuzz_names)
        message(FATAL_ERROR "fuzz target ${name} is missing from fuzz_names")
    endif()
    set(inputs ${FUZZ_SEED_DIR}/${name})
    if(F_SEEDS)
        list(APPEND inputs ${seed_folder})
    endif()
    # libFuzzer refuses a corpus folder that is absent; the replay skips it (so a target without seeds
    # still replays its regressions and its built-in inputs).
    if(EXISTS ${regressions} OR NOT TRIDENT_FUZZ)
        list(APPEND inputs ${regressions})
    endif()
    if(TRIDENT_FUZZ)
        # New inputs go to the first folder, a scratch one in the build tree (never the source tree).
        set(scratch ${CMAKE_CURRENT_BINARY_DIR}/ctest-corpus/${name})
        file(MAKE_DIRECTORY ${scratch})
        set(args -runs=${TRIDENT_FUZZ_RUNS} -timeout=5 -rss_limit_mb=2048 -seed=1 -print_final_stats=1)
        if(F_DICT)
            list(APPEND args -dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_DICT})
        endif()
        add_test(NAME fuzz.${name} COMMAND ${exe} ${args} ${scratch} ${inputs})
    else()
        add_test(NAME fuzz.${name} COMMAND ${exe} ${inputs})
    endif()
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
    set(TRIDENT_FUZZ_TARGETS ${TRIDENT_FUZZ_TARGETS} ${name} CACHE INTERNAL "")
endfunction()

trident_add_fuzz_target(tool_file DICT json.dict LIBS trident_config)
trident_add_fuzz_target(site_config DICT json.dict LIBS trident_kernel)
trident_add_fuzz_target(camera_calibration_json DICT json.dict LIBS trident_camera)
trident_add_fuzz_target(camera_calibration_yaml DICT yaml.dict LIBS trident_camera_calibration)
trident_add_fuzz_target(instrument_file DICT json.dict LIBS trident_instrument_calibration)
trident_add_fuzz_target(plan_file DICT json.dict LIBS trident_planning)
trident_add_fuzz_target(case_file DICT json.dict LIBS trident_navigation)
trident_add_fuzz_target(experiment_config DICT json.dict LIBS trident_experiment)
trident_add_fuzz_target(pose_text DICT csv.dict LIBS trident_instrument_calibration)
trident_add_fuzz_target(pose_csv DICT csv.dict LIBS trident_instrument_calibration)
trident_add_fuzz_target(point_csv DICT csv.dict LIBS trident_registration)
trident_add_fuzz_target(fiducial_layout DICT json.dict LIBS trident_registration)
trident_add_fuzz_target(sequence_mha DICT mha.dict LIBS trident_igt)
trident_add_fuzz_target(frame_timing DICT csv.dict LIBS trident_frame_io)
trident_add_fuzz_target(frame_image LIBS trident_frame_io)
trident_add_fuzz_target(dicom_file DICT dicom.dict LIBS trident_dicom)
trident_add_fuzz_target(dicom_series DICT dicom.dict LIBS trident_dicom)
trident_add_fuzz_target(igtl_message DICT igtl.dict LIBS trident_igt SEEDS trident_fuzz_igtl_seeds ${FUZZ_IGTL_SEED_DIR})
trident_add_fuzz_target(session_log DICT json.dict LIBS trident_navigation)
add_custom_target(trident_fuzz_all)
foreach(t IN LISTS TRIDENT_FUZZ_TARGETS)
    add_dependencies(trident_fuzz_all fuzz_${t})
endforeach()
