# Implant planning (paper section 2, step 5; BRIEF section 2): the implant library, the plan in the
# image frame bound to its series, HU sampling through the volume geometry, and the safety checks
# (nerve canal, neighbouring teeth and implants, bone coverage, apex in bone) with the plan file.
add_library(trident_planning SHARED
    src/implant_library.cpp src/volume_sampling.cpp src/geometry.cpp src/anatomy.cpp src/plan.cpp
    src/plan_file.cpp)
add_library(Trident::planning ALIAS trident_planning)
target_include_directories(trident_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_planning PUBLIC trident_sdk trident_config)
# The source tree's resources/ is the fallback for the default implant library in a build tree.
target_compile_definitions(trident_planning PRIVATE TRIDENT_SOURCE_RESOURCES="${PROJECT_SOURCE_DIR}/resources")
trident_own_target(trident_planning)
