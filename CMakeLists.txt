cmake_minimum_required(VERSION 3.22)
project(molesim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(MOLE_WERROR "Treat warnings as errors (CI)" OFF)
option(MOLE_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOLE_MPI "Build the OpenMPI sweep backend" OFF)
option(MOLE_FUZZ "Build with clang for the libFuzzer harnesses of tests/fuzz (set by the
  fuzz sub-build: a normal build with clang around makes it in build/fuzz)" OFF)

find_package(PkgConfig REQUIRED)
# mole_pkg(PREFIX module): a library dependency through pkg-config, as the imported target
# PkgConfig::PREFIX; recorded for molesim.pc (Requires.private) and the CMake package
function(mole_pkg prefix module)
  pkg_check_modules(${prefix} REQUIRED IMPORTED_TARGET GLOBAL ${module})
  set_property(GLOBAL APPEND PROPERTY MOLE_PKG_PREFIXES ${prefix})
  set_property(GLOBAL APPEND PROPERTY MOLE_PKG_MODULES ${module})
endfunction()
mole_pkg(YAML yaml-0.1)
mole_pkg(UDUNITS udunits) # values with units in scenes and --set (src/core/units.c)
mole_pkg(LAPACKE lapacke) # the damped closed form: dgeev, dgesvd (src/analytic/damped.c)
find_package(Threads REQUIRED)

# warnings and numerics for every target (style.md: -ffp-contract=off, never -ffast-math)
add_library(mole_warnings INTERFACE)
target_compile_options(mole_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wmissing-prototypes -Wstrict-prototypes -Wvla
  -ffp-contract=off -fno-math-errno $<$<BOOL:${MOLE_WERROR}>:-Werror>)
target_compile_definitions(mole_warnings INTERFACE _POSIX_C_SOURCE=200809L)
if(MOLE_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MOLE_FUZZ needs clang (-DCMAKE_C_COMPILER=clang)")
  endif()
  target_compile_options(mole_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(mole_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(MOLE_ASAN)
  # the pattern fill makes a read of an uninitialised local fail at once (a wild pointer, a
  # NaN) instead of passing on whatever the stack held
  target_compile_options(mole_warnings INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -ftrivial-auto-var-init=pattern)
  target_link_options(mole_warnings INTERFACE -fsanitize=address,undefined)
endif()

# ---- the library (design.md 3) ----------------------------------------------------------
# Each module is an OBJECT library (mole_<module>_obj); their objects make up
#   molesim          libmolesim.{so,a}, shared or static by BUILD_SHARED_LIBS, installed as
#                    molesim::molesim: only MOLE_API symbols are visible;
#   mole_internal    a static archive of the same objects for the executable and the tests
#                    (which may call internals), never installed.
# `mole_<module>` is an interface name for mole_internal, so a test links the module it tests.
option(BUILD_SHARED_LIBS "Build libmolesim as a shared library (the Python package needs it)" ON)
option(MOLE_ODE "Build the contact-detailed ODE engine (libode, libccd)" ON)

include(GNUInstallDirs)
if(MOLE_ODE)
  set(MOLE_HAS_ODE_01 1)
else()
  set(MOLE_HAS_ODE_01 0)
endif()
if(MOLE_MPI)
  set(MOLE_HAS_MPI_01 1)
else()
  set(MOLE_HAS_MPI_01 0)
endif()
configure_file(src/include/molesim/config.h.in include/molesim/config.h @ONLY)
add_library(mole_build INTERFACE)
target_include_directories(mole_build INTERFACE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_SOURCE_DIR}/src/include ${CMAKE_BINARY_DIR}/include)
target_link_libraries(mole_build INTERFACE mole_warnings)

set_property(GLOBAL PROPERTY MOLE_MODULES "")
set_property(GLOBAL PROPERTY MOLE_LINK_DEPS "m")
# mole_module(NAME SOURCES... [LINK deps...]): a module of the library; LINK names its private
# dependencies (imported targets), which the library links
function(mole_module name)
  cmake_parse_arguments(MOD "" "" "LINK" ${ARGN})
  add_library(${name}_obj OBJECT ${MOD_UNPARSED_ARGUMENTS})
  target_link_libraries(${name}_obj PRIVATE mole_build ${MOD_LINK})
  target_compile_definitions(${name}_obj PRIVATE MOLE_BUILDING_LIBRARY)
  set_target_properties(${name}_obj PROPERTIES C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ON)
  add_library(${name} INTERFACE)
  target_link_libraries(${name} INTERFACE mole_internal)
  set_property(GLOBAL APPEND PROPERTY MOLE_MODULES ${name})
  set_property(GLOBAL APPEND PROPERTY MOLE_LINK_DEPS ${MOD_LINK})
endfunction()

# modules: core <- model <- analytic, sim, io <- sweep <- cli (design.md 3)
mole_module(mole_core src/core/core.c src/core/atomic.c src/core/crc32c.c src/core/format.c
  src/core/plugin.c LINK ${CMAKE_DL_LIBS})
# units apart from core: core stays libc-only (the drawing module links core's objects)
mole_module(mole_units src/core/units.c LINK PkgConfig::UDUNITS Threads::Threads)
mole_module(mole_model src/model/params.c src/model/stroke.c src/model/geometry.c
  src/model/engine.c src/model/soil.c)
mole_module(mole_analytic src/analytic/hybrid.c src/analytic/exact.c src/analytic/damped.c
  src/analytic/rk45.c src/analytic/engines.c src/analytic/fullstroke.c src/analytic/tip.c
  LINK PkgConfig::LAPACKE)
mole_module(mole_io src/io/scene.c src/io/output.c src/io/csv.c LINK PkgConfig::YAML)

add_executable(molesim src/cli/main.c src/cli/engines.c src/cli/cmd_run.c
  src/cli/cmd_compare.c src/cli/cmd_bench.c src/cli/paper.c)
target_link_libraries(molesim PRIVATE mole_internal mole_build)
target_compile_definitions(molesim PRIVATE MOLE_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets"
  MOLE_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes")
set_target_properties(molesim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# the larger parts each bring their library and their cli sources (cmd_*.c) to molesim
if(MOLE_ODE)
  add_subdirectory(src/sim)  # ODE engine (libode, libccd)
endif()
add_subdirectory(src/sweep)  # parameter sweeps, MPI, merge, reproduce
add_subdirectory(src/viz)    # stroke -> frame description, playback schedule, plot panels
add_subdirectory(src/paper)  # the published numbers, the reproduction table and report
add_subdirectory(render)     # OSMesa frames and videos, PLplot plots
# the binding API for languages (molesim/bind.h): over sweep, sim and io
mole_module(mole_bind src/bind/bind.c)
add_subdirectory(src/design) # optimize (NLopt) and fit (GSL)
add_subdirectory(src/drive)  # many strokes: the cycle, refusal, the HP3 question (GSL)

# the two link products of the modules' objects (see above), then install and packaging
include(src/cmake/library.cmake)

enable_testing()
add_subdirectory(tests)
add_subdirectory(src/python) # the Python package: its tests and installation
