# render: OSMesa frames and videos, PLplot plots (issue 5). The only place that includes GL;
# it depends on core alone and sees plain frame descriptions (molesim/render.h), never ODE or
# the engines. The drawing is the loadable module libmolesim-render.so (issue 8 item 5): the
# executable links only the loader, so commands that do not draw never map OSMesa, libLLVM,
# PLplot or FreeType.
include(GNUInstallDirs)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

# the drawing code, as a static library the module and the render tests link (the tests get
# core from the library they link as well); position independent, for the module
# link OSMesa only, never libGL: with libGL first every GL call silently does nothing
add_library(mole_render STATIC render.c fxaa.c mesh.c text.c files.c plot.c)
set_target_properties(mole_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(mole_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mole_render PUBLIC mole_build
  PRIVATE PkgConfig::OSMESA PkgConfig::PNG PkgConfig::FREETYPE PkgConfig::PLPLOT m)

# the module: the drawing code and core's objects (mole_error), nothing else of the library;
# exports mole_render_api only (module.map). Built next to the executable, where the loader
# looks first.
add_library(molesim_render MODULE api.c $<TARGET_OBJECTS:mole_core_obj>)
target_link_libraries(molesim_render PRIVATE mole_render)
target_link_options(molesim_render PRIVATE -Wl,--no-undefined
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/module.map)
set_property(TARGET molesim_render APPEND PROPERTY LINK_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/module.map)
set_target_properties(molesim_render PROPERTIES OUTPUT_NAME molesim-render PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} C_VISIBILITY_PRESET hidden)
target_compile_definitions(molesim_render PRIVATE MOLE_BUILDING_LIBRARY)
install(TARGETS molesim_render LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# the loader (libdl only) is part of libmolesim: a library user draws through the module too
mole_module(mole_render_loader loader.c LINK ${CMAKE_DL_LIBS})
target_compile_definitions(mole_render_loader_obj PRIVATE
  MOLE_RENDER_LIBDIR="${CMAKE_INSTALL_FULL_LIBDIR}")

target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_render.c
  ${CMAKE_SOURCE_DIR}/src/cli/cmd_plot.c)
target_link_libraries(molesim PRIVATE mole_render_loader mole_viz)
add_dependencies(molesim molesim_render)
