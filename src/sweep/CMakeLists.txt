# sweeps: grids, forked workers, resumable files, shards and merge, the optional MPI backend
# (design.md 3: sweep depends on model and io; the engine arrives as a MoleEngineFn)
add_library(mole_sweep STATIC grid.c sweep.c files.c)
target_link_libraries(mole_sweep PUBLIC mole_model mole_io)

if(MOLE_MPI)
  # OpenMPI through pkg-config (Debian libopenmpi-dev ships ompi-c.pc / mpi.pc)
  pkg_check_modules(MPI_C REQUIRED IMPORTED_TARGET ompi-c)
  target_sources(mole_sweep PRIVATE mpi.c)
  target_link_libraries(mole_sweep PRIVATE PkgConfig::MPI_C)
  target_compile_definitions(mole_sweep PRIVATE MOLE_HAVE_MPI=1)
  find_program(MOLE_MPIRUN NAMES mpirun mpiexec REQUIRED)
endif()

target_sources(molesim PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/cmd_sweep.c)
target_link_libraries(molesim PRIVATE mole_sweep)
