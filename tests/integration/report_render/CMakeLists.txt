# VTK-rendered report figures on a private Xvfb (the tests run without DISPLAY). The PNGs are kept in
# <build>/tests/integration/report_render/figures for a look.
if(NOT TARGET trident_report_render)
    return()
endif()
if(NOT TARGET MPI::MPI_C)
    add_library(MPI::MPI_C INTERFACE IMPORTED)  # see core/platform/report_render
endif()
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel IOImage)
if(NOT VTK_FOUND)
    return()
endif()
# LSan: leaks reported at exit inside Mesa, X and VTK's OpenGL internals only (lsan.supp).
trident_add_test(report_render_vtk_test LABEL integration SOURCES report_render_vtk_test.cpp
    LIBS trident_report_render VTK::IOImage VTK::CommonDataModel
    PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
target_compile_definitions(report_render_vtk_test PRIVATE
    TRIDENT_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/figures")
