# One folder per plugin; each is a thin adapter of a core library to an SDK interface.
add_subdirectory(simulated_tracker)
add_subdirectory(trinocular_nir_tracker)
add_subdirectory(frame_folder)
foreach(plugin dicom_cbct_loader fiducial_registration implant_planner deviation_report)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${plugin}/CMakeLists.txt)
        add_subdirectory(${plugin})
    endif()
endforeach()
