# The trinocular tracking pipeline: camera checks, detection, matching, identification, status.
add_library(trident_tracking SHARED src/pipeline.cpp src/settings_json.cpp)
add_library(Trident::tracking ALIAS trident_tracking)
target_include_directories(trident_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_tracking PUBLIC trident_camera trident_matching trident_detection trident_config
    PRIVATE trident_tool_identification trident_detection_opencv)
trident_own_target(trident_tracking)
