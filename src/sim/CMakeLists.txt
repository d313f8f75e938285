# ODE engine (issue 4): the only module that includes ODE (design.md 3)
mole_pkg(ODE ode)
mole_pkg(CCD ccd)

mole_module(mole_sim scene.c trap.c run.c probe.c convergence.c LINK PkgConfig::ODE PkgConfig::CCD)

# the libccd call counter of the collider probe: programs only, never the library (it
# interposes libccd's ccdMPRPenetration and forwards through dlsym RTLD_NEXT: libdl)
target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_ode.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ccd_count.c)
target_link_libraries(molesim PRIVATE ${CMAKE_DL_LIBS})
