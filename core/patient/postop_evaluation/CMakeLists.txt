# Post-operative evaluation from CBCT: the post-op scan registered to the pre-op one (ITK, mutual
# information, rigid), the implant found and fitted in it, its deviation from the plan (core/patient/deviation),
# the JSON record and the fused figures. ITK is private and confined to src/itk_bridge.cpp (ITK bundles its own Eigen 3.3,
# which clashes with the system Eigen in one translation unit).
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKRegistrationMethodsv4 ITKMetricsv4 ITKOptimizersv4 ITKTransform
    ITKImageGrid ITKSmoothing ITKSpatialObjects ITKImageFunction ITKStatistics)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(trident_postop_evaluation SHARED
    src/refusal.cpp src/volume_ops.cpp src/itk_bridge.cpp src/rigid.cpp src/implant.cpp src/evaluate.cpp src/figures.cpp)
add_library(Trident::postop_evaluation ALIAS trident_postop_evaluation)
target_include_directories(trident_postop_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_postop_evaluation SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(trident_postop_evaluation
    PUBLIC trident_sdk trident_deviation nlohmann_json::nlohmann_json
    PRIVATE ${ITK_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs)
# Never in a unity translation unit with the others (ITK's Eigen beside the system's).
set_source_files_properties(src/itk_bridge.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
trident_own_target(trident_postop_evaluation)
