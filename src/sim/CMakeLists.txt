# ODE engine (issue 4): the only module that includes ODE (design.md 3)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)

add_library(mole_sim STATIC scene.c run.c probe.c)
target_include_directories(mole_sim PUBLIC ${CMAKE_SOURCE_DIR}/src)
# probe.c forwards libccd's MPR entry through dlsym (RTLD_NEXT): libdl
target_link_libraries(mole_sim PUBLIC mole_model PRIVATE PkgConfig::ODE PkgConfig::CCD
  ${CMAKE_DL_LIBS})

target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_ode.c)
target_link_libraries(molesim PRIVATE mole_sim mole_analytic)
target_compile_definitions(molesim PRIVATE MOLE_HAVE_ODE)
