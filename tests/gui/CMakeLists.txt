# Tests of the clinical app (apps/trident_gui).
#   gui_model_test (label unit): the Qt-free model with the simulator plugin: tracking thread, QA driver,
#                                the whole case from CBCT to deviation report, reopening a case.
#   gui_app_test (label gui):    the app under Xvfb, driven through its widgets; screenshots of every step in
#                                <build>/tests/gui/screenshots. Also: axis and drill calibration against the
#                                simulated handpiece's truth, the drilled axis drawn in the verify step, a
#                                tracker disconnect mid-navigation (alarm, sound, Reconnect), bad alarm sounds.
if(NOT TARGET trident_gui_model)
    return()
endif()

trident_add_test(gui_model_test LABEL unit SOURCES model_test.cpp LIBS trident_gui_model)
add_dependencies(gui_model_test simulated_tracker fiducial_registration trace_registration instrument_file dicom_cbct_loader postop_evaluation)

if(NOT TARGET trident_gui_widgets)
    return()
endif()
find_program(TRIDENT_XVFB Xvfb)
if(NOT TRIDENT_XVFB)
    message(STATUS "gui tests: Xvfb not found; gui_app_test is not built")
    return()
endif()
find_package(Qt5 COMPONENTS Test REQUIRED)
trident_add_test(gui_app_test LABEL gui SOURCES app_test.cpp LIBS trident_gui_widgets trident_virtual_display Qt5::Test)
add_dependencies(gui_app_test simulated_tracker trident_gui stalling_fixture fiducial_registration trace_registration)
target_compile_definitions(gui_app_test PRIVATE TRIDENT_GUI_BIN="$<TARGET_FILE:trident_gui>"
    TRIDENT_ENGINE_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/engine-fixture-plugins"
    TRIDENT_GUI_SHOTS="${CMAKE_CURRENT_BINARY_DIR}/screenshots")
# Every test process starts its own Xvfb (software OpenGL); LSan is told about leaks in the X, GL, font and
# Qt libraries only (lsan.supp). The environment is set on the discovered tests by gui_test_env.cmake.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/gui_test_env.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gui_test_env.cmake
"if(gui_app_test_TESTS)
  set_tests_properties(\${gui_app_test_TESTS} PROPERTIES ENVIRONMENT
    \"TRIDENT_GUI_TEST_XVFB=1;QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0\")
endif()
")
