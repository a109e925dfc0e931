# LED marker detection of the trinocular NIR tracker (paper 2.1.2): the hand-written hot path, and the
# OpenCV baseline it is benchmarked and checked against.
add_library(trident_detection SHARED
    src/params.cpp src/blob.cpp src/result.cpp src/background.cpp src/detector.cpp)
add_library(Trident::detection ALIAS trident_detection)
target_include_directories(trident_detection PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_detection PUBLIC trident_sdk)
trident_own_target(trident_detection)

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(trident_detection_opencv SHARED src/opencv_baseline.cpp)
add_library(Trident::detection_opencv ALIAS trident_detection_opencv)
target_include_directories(trident_detection_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(trident_detection_opencv PUBLIC trident_detection PRIVATE opencv_core opencv_imgproc)
trident_own_target(trident_detection_opencv)
