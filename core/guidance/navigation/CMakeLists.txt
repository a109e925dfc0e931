# Navigation (paper section 2.4): guidance against the plan, the navigator with its alarms, the append-only
# session log and its replay, and the case workflow.
add_library(trident_navigation SHARED src/guidance.cpp src/navigator.cpp src/session_log.cpp src/workflow.cpp src/case_setup.cpp)
add_library(Trident::navigation ALIAS trident_navigation)
target_include_directories(trident_navigation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_navigation PUBLIC trident_sdk trident_config trident_kernel
    PRIVATE trident_instrument_calibration trident_planning)
trident_own_target(trident_navigation)
