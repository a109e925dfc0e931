trident_add_test(planning_test LABEL unit
    SOURCES sampling_test.cpp geometry_test.cpp library_test.cpp plan_test.cpp plan_file_test.cpp plugin_test.cpp
    LIBS trident_planning trident_kernel)
add_dependencies(planning_test implant_planner)
