# ODE engine: to be filled in by the ODE-engine work (issue 4)
target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_ode.c)
