# ctest labels (style.md): unit, physics, regression, render
function(mole_test name label)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS ${label}
    ENVIRONMENT "MOLE_SCENES_DIR=${CMAKE_SOURCE_DIR}/scenes;MOLESIM=$<TARGET_FILE:molesim>")
endfunction()

# areas with their own tests
foreach(area sim sweep render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
