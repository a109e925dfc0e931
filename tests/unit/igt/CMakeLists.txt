find_package(OpenIGTLink REQUIRED PATHS /usr/lib/openigtlink)
trident_add_test(igt_test LABEL unit SOURCES sequence_file_test.cpp tool_poses_test.cpp igtl_codec_test.cpp
    LIBS trident_igt ${OpenIGTLink_LIBRARIES})
target_include_directories(igt_test SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
target_link_directories(igt_test PRIVATE ${OpenIGTLink_LIBRARY_DIRS})
trident_add_test(igt_touch_test LABEL unit SOURCES touch_detector_test.cpp LIBS trident_igt)
