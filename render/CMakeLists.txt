# rendering: to be filled in by the render work (issue 5)
target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_render.c)
