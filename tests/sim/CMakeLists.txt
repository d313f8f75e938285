# ODE engine tests (issue 4). They include src/sim internals on purpose and so see ODE.
pkg_check_modules(ODE_T REQUIRED IMPORTED_TARGET ode)

mole_test(test_ode_physics physics test_ode_physics.c)
target_link_libraries(test_ode_physics PRIVATE mole_sim mole_analytic PkgConfig::ODE_T)

mole_test(test_ode_regression regression test_ode_regression.c)
target_link_libraries(test_ode_regression PRIVATE mole_sim mole_analytic)

mole_test(test_ode_guards unit test_ode_guards.c ${CMAKE_SOURCE_DIR}/src/sim/ccd_count.c)
target_link_libraries(test_ode_guards PRIVATE mole_sim mole_analytic PkgConfig::ODE_T ${CMAKE_DL_LIBS})
set_property(TEST test_ode_guards APPEND PROPERTY ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-ode-trap.supp")

mole_test(test_ode_determinism regression test_ode_determinism.c)
target_link_libraries(test_ode_determinism PRIVATE mole_sim Threads::Threads)

# random groups across the sanity ranges (issue 13): a measurement, run on demand (README,
# "The ODE engine across the sanity ranges"), not by ctest: 2000 groups take ~30 min
add_executable(ode_groups ode_groups.c)
target_include_directories(ode_groups PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ode_groups PRIVATE mole_sim mole_analytic mole_io)

# issue 13: the engine on the edges of the sanity ranges
mole_test(test_ode_edges regression test_ode_edges.c)
target_link_libraries(test_ode_edges PRIVATE mole_sim mole_analytic)

# the engine's pinned answers (regenerate deliberately: see the test's header)
mole_test(test_ode_answers regression test_ode_answers.c)
target_link_libraries(test_ode_answers PRIVATE mole_sim)
set_property(TEST test_ode_answers APPEND PROPERTY ENVIRONMENT
  "MOLE_ANSWERS=${CMAKE_CURRENT_SOURCE_DIR}/answers/ode.txt")

# the soil on the ODE engine against the exact engine and rk45 (issue 10)
mole_test(test_ode_soil physics test_ode_soil.c)
target_link_libraries(test_ode_soil PRIVATE mole_sim mole_analytic)

# the full stroke against the exact engine (issue 9): a subset here, all 300 with MOLE_FULL=1
mole_test(test_ode_fullstroke physics test_ode_fullstroke.c)
target_link_libraries(test_ode_fullstroke PRIVATE mole_sim mole_analytic)
