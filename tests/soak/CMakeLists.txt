# The soak test (docs/igt.md, "Soak"): `trident run` at 300 Hz with the OpenIGTLink server and the PLUS
# recorder while loopback clients read, reconnect, stall, send garbage and churn; memory, descriptors, drops to
# the reading clients and the recording are checked. A plain executable (not GoogleTest): scripts/soak.sh runs
# it for minutes, ctest for 60 s (30 s in sanitizer builds).
if(NOT TARGET trident)
    return()
endif()
add_executable(soak_driver soak_driver.cpp)
target_link_libraries(soak_driver PRIVATE trident_igt Threads::Threads)
target_compile_definitions(soak_driver PRIVATE
    TRIDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRIDENT_BIN="$<TARGET_FILE:trident>")
# As trident_add_test: the driver itself is not instrumented in sanitizer builds (it links the runtime);
# the trident process it soaks keeps the build's sanitizers.
if(TRIDENT_SANITIZERS)
    target_compile_options(soak_driver PRIVATE -fno-sanitize=all)
endif()
set_target_properties(soak_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
trident_own_target(soak_driver)
add_dependencies(soak_driver trident simulated_tracker openigtlink_server plus_recorder)

# Alone (RUN_SERIAL): other tests on the same cores would cost it its 300 Hz. Under the sanitizers trident still
# runs at 300 Hz (measured under ASan + UBSan: 300.2 Hz over 30 s, 300.0 Hz over 60 s), for 30 s, and VmRSS
# growth is reported, not checked: ASan's quarantine grows it by 36-43 % after warm-up (flat, +0.1 %, with
# quarantine_size_mb=0); LeakSanitizer checks leaks when trident exits instead (a leak fails the exit code).
if(TRIDENT_SANITIZERS)
    set(soak_seconds 30)
    set(soak_rss --max-rss-growth off)
else()
    set(soak_seconds 60)
    set(soak_rss)
endif()
add_test(NAME e2e.soak COMMAND soak_driver --duration ${soak_seconds} ${soak_rss})
set_tests_properties(e2e.soak PROPERTIES LABELS e2e RUN_SERIAL TRUE TIMEOUT 240)
