# The deviation report's plots rendered with VTK (charts and a 3D snapshot, off-screen to PNG), on the
# current X display or a private Xvfb (core/guidance/virtual_display); falls back to core/patient/deviation's SVG plots.
# Kept apart from core/patient/deviation so the maths library links neither VTK nor X.
if(NOT TARGET MPI::MPI_C)
    # Debian's VTK 9.1 config references MPI::MPI_C through VTK::mpi, which we never use.
    add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9 QUIET COMPONENTS
    CommonCore CommonDataModel CommonColor ChartsCore ViewsContext2D RenderingContext2D RenderingContextOpenGL2
    RenderingCore RenderingOpenGL2 RenderingFreeType FiltersSources FiltersCore IOImage InteractionStyle)
find_package(X11)
add_library(trident_report_render SHARED src/report_render.cpp)
add_library(Trident::report_render ALIAS trident_report_render)
target_include_directories(trident_report_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trident_report_render PUBLIC trident_deviation)
if(VTK_FOUND AND X11_FOUND)  # X11_FOUND: core/guidance/virtual_display is built too (configured after this folder)
    target_sources(trident_report_render PRIVATE src/vtk_figures.cpp)
    target_compile_definitions(trident_report_render PRIVATE TRIDENT_REPORT_RENDER_VTK)
    target_link_libraries(trident_report_render PUBLIC trident_virtual_display PRIVATE ${VTK_LIBRARIES} X11::X11)
    vtk_module_autoinit(TARGETS trident_report_render MODULES ${VTK_LIBRARIES})
    # Never unloaded (nor VTK with it): VTK 9.1 crashes at exit when a plugin that linked it is dlclosed.
    target_link_options(trident_report_render PRIVATE -Wl,-z,nodelete)
else()
    message(STATUS "report_render: VTK 9 or Xlib not found; reports use the SVG plots only")
endif()
trident_own_target(trident_report_render)

