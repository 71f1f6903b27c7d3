# org_add_library(NAME folder PUBLIC_LIBS ... PRIVATE_LIBS ...)
# One static library per source folder, from every .cc file in the folder
# (and its subfolders), so adding a concept (name.h + name.cc) needs no CMake edit.
function(org_add_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_LIBS;PRIVATE_LIBS;EXCLUDE" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  foreach(pattern ${ARG_EXCLUDE})
    list(FILTER sources EXCLUDE REGEX "${pattern}")
  endforeach()
  if(NOT sources)
    # A folder whose first concept has not landed yet.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC_LIBS})
    return()
  endif()
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
endfunction()

# org_add_tests(folder LIBS ...): one test binary per tests/<folder>/*_test.cc,
# registered with ctest as <folder>/<name>_test. Files named *_e2e_test.cc
# render, train or run the CLI end to end: they get the label e2e, so the
# sanitizer run can leave them out, and ORG_BUILD_E2E_TESTS=OFF does not
# build them at all.
function(org_add_tests folder)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  foreach(test_source ${tests})
    get_filename_component(test_name ${test_source} NAME_WE)
    set(labels ${folder})
    if(test_name MATCHES "_e2e_test$")
      if(NOT ORG_BUILD_E2E_TESTS)
        continue()
      endif()
      list(APPEND labels e2e)
    endif()
    set(target ${folder}_${test_name})
    add_executable(${target} ${test_source})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} org_test_support GTest::gtest GTest::gtest_main GTest::gmock)
    add_test(NAME ${folder}/${test_name} COMMAND ${target})
    set_tests_properties(${folder}/${test_name} PROPERTIES
      ENVIRONMENT "ORG_BINARY=$<TARGET_FILE:org>;ORG_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      LABELS "${labels}")
  endforeach()
endfunction()
