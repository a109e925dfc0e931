# Frame triplets on disk (BRIEF section 4), read and written with OpenCV's image codecs.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
add_library(trident_frame_io SHARED src/frame_folder.cpp src/recording_source.cpp)
add_library(Trident::frame_io ALIAS trident_frame_io)
target_include_directories(trident_frame_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_frame_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(trident_frame_io PUBLIC trident_sdk Threads::Threads PRIVATE trident_config opencv_core opencv_imgcodecs)
trident_own_target(trident_frame_io)
