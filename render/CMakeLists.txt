# render: OSMesa frames and videos, PLplot plots (issue 5). The only place that includes GL;
# it depends on core alone and sees plain frame descriptions, never ODE or the engines.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

# link OSMesa only, never libGL: with libGL first every GL call silently does nothing
add_library(mole_render STATIC render.c mesh.c text.c files.c plot.c)
target_include_directories(mole_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mole_render PUBLIC mole_core
  PRIVATE PkgConfig::OSMESA PkgConfig::PNG PkgConfig::FREETYPE PkgConfig::PLPLOT)

target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_render.c
  ${CMAKE_SOURCE_DIR}/src/cli/cmd_plot.c)
target_link_libraries(molesim PRIVATE mole_render)
