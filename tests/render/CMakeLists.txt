# render tests (issue 5): the renderer on its own, and molesim render / plot end to end.
# They skip (exit 77) only where OSMesa cannot give a context; ffmpeg, ffprobe and PLplot's
# cairo driver are expected (.ci/install-deps installs them).
mole_test(test_render_frame render test_render_frame.c)
target_link_libraries(test_render_frame PRIVATE mole_render)
set_tests_properties(test_render_frame PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

mole_test(test_render_cli render test_render_cli.c)
target_link_libraries(test_render_cli PRIVATE mole_render)
set_tests_properties(test_render_cli PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 90)
add_dependencies(test_render_cli molesim)
