# Marker-free "trace" registration: the enamel surface extracted from the CBCT (ITK segmentation,
# VTK iso-surface and closest-point locator) and a robust point-to-plane ICP of pointer-traced
# tooth surfaces onto it, with refusals and a predicted error at the targets.
# ITK and VTK stay private: their headers are included only by src/segmentation.cpp and
# src/enamel_surface.cpp.
find_package(ITK REQUIRED COMPONENTS ITKCommon ITKThresholding ITKConnectedComponents ITKSmoothing)
if(NOT TARGET MPI::MPI_C)
    # Debian's VTK 9.1 config references MPI::MPI_C through VTK::mpi, which we never use.
    add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore)
add_library(trident_surface_registration SHARED
    src/segmentation.cpp src/enamel_surface.cpp src/trace.cpp src/refusal.cpp src/result_json.cpp)
add_library(Trident::surface_registration ALIAS trident_surface_registration)
target_include_directories(trident_surface_registration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(trident_surface_registration SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(trident_surface_registration
    PUBLIC trident_sdk nlohmann_json::nlohmann_json
    PRIVATE trident_registration ${ITK_LIBRARIES} ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS trident_surface_registration MODULES ${VTK_LIBRARIES})
# Never unloaded (nor VTK with it): VTK 9.1 crashes at exit when a plugin that linked it is dlclosed.
target_link_options(trident_surface_registration PRIVATE -Wl,-z,nodelete)
if(TRIDENT_SANITIZERS MATCHES "undefined")
    # ITK 5.2's own header code offsets a null buffer pointer (ScanlineFilterCommon::SetupLineOffsets,
    # instantiated by itk::ConnectedComponentImageFilter, on an image without a buffer).
    set_source_files_properties(src/segmentation.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=pointer-overflow)
endif()
trident_own_target(trident_surface_registration)
