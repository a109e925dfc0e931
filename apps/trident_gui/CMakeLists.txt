# trident-gui: the clinical application (Qt 5 Widgets + VTK 9, from Debian).
#
# trident_gui_model: case state, tracking thread, QA driver; no Qt, unit-testable without X.
# trident_gui_widgets: the views and panels (only views_vtk.cpp includes VTK headers), the alarm sound, one
#                      widget per workflow step (src/steps/), the QA console and the main window.
# trident-gui: main.cpp.

add_library(trident_gui_model STATIC
    model/src/tracking_service.cpp
    model/src/case_model.cpp
    model/src/qa_driver.cpp
    model/src/live_touches.cpp
    model/src/panoramic.cpp)
target_include_directories(trident_gui_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/model/include)
target_link_libraries(trident_gui_model PUBLIC
    trident_kernel trident_navigation trident_navigation_engine trident_simulation trident_dicom trident_phantom trident_planning
    trident_registration trident_instrument_calibration trident_deviation trident_igt Threads::Threads)
set_target_properties(trident_gui_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
trident_own_target(trident_gui_model)

find_package(Qt5 COMPONENTS Widgets QUIET)
if(NOT TARGET MPI::MPI_C)
    # Debian's VTK 9.1 config references MPI::MPI_C through VTK::mpi, which we never use.
    add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9 QUIET COMPONENTS
    CommonCore CommonDataModel CommonTransforms FiltersCore FiltersGeneral FiltersSources ImagingCore
    RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle GUISupportQt)
if(NOT Qt5_FOUND OR NOT VTK_FOUND)
    message(STATUS "trident-gui: Qt 5 Widgets or VTK 9 not found; the clinical app is not built")
    return()
endif()
set(TRIDENT_GUI_BUILT ON PARENT_SCOPE)

add_library(trident_gui_widgets STATIC
    src/alarm_sound.cpp
    src/views_vtk.cpp
    src/panels.cpp
    src/display_meter.cpp
    src/steps/step_widgets.cpp
    src/steps/step.cpp
    src/steps/load_image_step.cpp
    src/steps/plan_step.cpp
    src/steps/calibrate_instrument_step.cpp
    src/steps/register_step.cpp
    src/steps/navigate_step.cpp
    src/steps/verify_step.cpp
    src/qa_console.cpp
    src/main_window.cpp
    src/app.cpp)
target_include_directories(trident_gui_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(trident_gui_widgets PUBLIC trident_gui_model Qt5::Widgets ${VTK_LIBRARIES})
set_target_properties(trident_gui_widgets PROPERTIES POSITION_INDEPENDENT_CODE ON)
vtk_module_autoinit(TARGETS trident_gui_widgets MODULES ${VTK_LIBRARIES})
# The alarm sound (QSoundEffect) when Qt 5 Multimedia is there (Debian: qtmultimedia5-dev); else alarms are silent
# and the app says why where a site asks for a sound.
find_package(Qt5 COMPONENTS Multimedia QUIET)
if(TARGET Qt5::Multimedia)
    target_link_libraries(trident_gui_widgets PUBLIC Qt5::Multimedia)
    target_compile_definitions(trident_gui_widgets PRIVATE TRIDENT_GUI_HAVE_MULTIMEDIA=1)
else()
    message(STATUS "trident-gui: Qt 5 Multimedia not found; alarm sounds are not played")
endif()
trident_own_target(trident_gui_widgets)

add_executable(trident_gui src/main.cpp)
target_link_libraries(trident_gui PRIVATE trident_gui_widgets)
set_target_properties(trident_gui PROPERTIES OUTPUT_NAME trident-gui
)
trident_own_target(trident_gui)
install(TARGETS trident_gui RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
