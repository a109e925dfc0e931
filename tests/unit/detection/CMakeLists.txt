trident_add_test(detection_test LABEL unit
    SOURCES detector_test.cpp rejection_test.cpp roi_test.cpp bad_input_test.cpp opencv_baseline_test.cpp
        allocation_test.cpp
    LIBS trident_detection trident_detection_opencv)

# Benchmark (not a test): bin/detection_bench.
find_package(benchmark REQUIRED)
add_executable(detection_bench detection_bench.cpp)
target_link_libraries(detection_bench PRIVATE trident_detection trident_detection_opencv benchmark::benchmark)
set_target_properties(detection_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
trident_own_target(detection_bench)
