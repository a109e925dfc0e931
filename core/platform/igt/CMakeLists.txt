# OpenIGTLink streaming (server, client, v3 extended header + metadata over libOpenIGTLink 1.11) and
# PLUS sequence files (reader, streaming writer, tool poses for calibration and registration).
find_package(OpenIGTLink REQUIRED PATHS /usr/lib/openigtlink)
add_library(trident_igt SHARED
    src/igtl_codec.cpp src/sequence_file.cpp src/tracking_sequence.cpp src/touch_detector.cpp src/server.cpp src/client.cpp)
add_library(Trident::igt ALIAS trident_igt)
target_include_directories(trident_igt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_igt SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
target_link_directories(trident_igt PRIVATE ${OpenIGTLink_LIBRARY_DIRS})
target_link_libraries(trident_igt PUBLIC trident_sdk trident_instrument_calibration
    PRIVATE ${OpenIGTLink_LIBRARIES} Threads::Threads)
trident_own_target(trident_igt)
