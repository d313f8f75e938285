# sweeps: to be filled in by the sweep work (issue 3)
target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_sweep.c)
