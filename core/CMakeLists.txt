# The kernel and the algorithm libraries shared by plugins and apps; each its own library.
add_subdirectory(config)
add_subdirectory(kernel)
add_subdirectory(simulation)
foreach(component camera triangulation matching detection image_simulation frame_io tool_identification instrument_calibration tracking
        dicom phantom registration planning deviation camera_calibration navigation experiment)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
        add_subdirectory(${component})
    endif()
endforeach()
