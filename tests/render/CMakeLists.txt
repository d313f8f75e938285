# render tests (issue 5): the renderer on its own, and molesim render / plot end to end.
# They skip (exit 77) only where OSMesa cannot give a context; ffmpeg, ffprobe and PLplot's
# cairo driver are expected (.ci/install-deps installs them).
mole_test(test_render_frame render test_render_frame.c)
target_link_libraries(test_render_frame PRIVATE mole_render)
set_tests_properties(test_render_frame PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# the FXAA pass: edges blended, the overlay drawn after it unfiltered
mole_test(test_fxaa render test_fxaa.c)
target_link_libraries(test_fxaa PRIVATE mole_render)
set_tests_properties(test_fxaa PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

mole_test(test_render_cli render test_render_cli.c)
target_link_libraries(test_render_cli PRIVATE mole_render)
set_tests_properties(test_render_cli PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 90)
add_dependencies(test_render_cli molesim)

# a dying ffmpeg: an error, and the process's SIGPIPE disposition untouched (no drawing)
mole_test(test_video_pipe render test_video_pipe.c)
target_link_libraries(test_video_pipe PRIVATE mole_render)
set_tests_properties(test_video_pipe PROPERTIES TIMEOUT 60)

# asan builds: system libraries that keep memory until exit (lsan.supp says which and why);
# the environment reaches the molesim processes the cli test starts
foreach(t test_render_frame test_fxaa test_render_cli)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endforeach()

# drawing loads only when drawing: ldd, the loader's list of loaded objects, a missing module
add_test(NAME test_drawing_on_demand COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_drawing_on_demand.sh
  $<TARGET_FILE:molesim> ${CMAKE_SOURCE_DIR}/scenes)
set_tests_properties(test_drawing_on_demand PROPERTIES LABELS render TIMEOUT 60)

# viz on its own: schedule, phase, frame description (no drawing library linked)
mole_test(test_viz unit test_viz.c)
target_link_libraries(test_viz PRIVATE mole_viz)
