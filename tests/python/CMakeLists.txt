# The Python tools' tests (tools/chute_tools): one ctest test per tests/python/test_*.py, named
# python.<name>, each running pytest from the source root (pytest.ini puts tools/ on sys.path).
#
# The interpreter is chosen here, at configure time: the first of the python3 on PATH and
# /usr/bin/python3 that imports pytest, matplotlib and numpy, cached as CHUTE_TEST_PYTHON. With
# none, a test that fails says so: the tools would go untested without anyone noticing a skip.
if(NOT CHUTE_TEST_PYTHON)
  find_program(CHUTE_PATH_PYTHON3 NAMES python3 PATHS ENV PATH NO_DEFAULT_PATH)
  mark_as_advanced(CHUTE_PATH_PYTHON3)
  foreach(candidate IN ITEMS "${CHUTE_PATH_PYTHON3}" /usr/bin/python3)
    if(NOT candidate OR NOT EXISTS "${candidate}")
      continue()
    endif()
    execute_process(COMMAND "${candidate}" -c "import pytest, matplotlib, numpy"
                    RESULT_VARIABLE chute_python_status OUTPUT_QUIET ERROR_QUIET)
    if(chute_python_status EQUAL 0)
      set(CHUTE_TEST_PYTHON "${candidate}" CACHE FILEPATH
          "Python interpreter with pytest, matplotlib and numpy for the tests of tools/" FORCE)
      break()
    endif()
  endforeach()
endif()

if(CHUTE_TEST_PYTHON)
  message(STATUS "chute: the Python tools' tests run with ${CHUTE_TEST_PYTHON}")
  file(GLOB CHUTE_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
  foreach(test_file IN LISTS CHUTE_PYTHON_TESTS)
    get_filename_component(test_name "${test_file}" NAME_WE)
    string(REGEX REPLACE "^test_" "" test_name "${test_name}")
    add_test(NAME python.${test_name}
             COMMAND "${CHUTE_TEST_PYTHON}" -m pytest -q -p no:cacheprovider "${test_file}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    # No __pycache__ folders left in the source tree by a test run.
    set_tests_properties(python.${test_name} PROPERTIES LABELS python TIMEOUT 600
                         ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  endforeach()
else()
  set(chute_no_python "no Python interpreter for the tests of tools/: neither python3 on PATH \
(${CHUTE_PATH_PYTHON3}) nor /usr/bin/python3 can import pytest, matplotlib and numpy. Install them \
(Debian: apt install python3-pytest python3-matplotlib python3-numpy) and configure again, or \
pass -DCHUTE_TEST_PYTHON=/path/to/python3.")
  message(WARNING "chute: ${chute_no_python}")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/no-test-python.cmake"
       "message(FATAL_ERROR [==[${chute_no_python}]==])\n")
  add_test(NAME python.interpreter
           COMMAND "${CMAKE_COMMAND}" -P "${CMAKE_CURRENT_BINARY_DIR}/no-test-python.cmake")
  set_tests_properties(python.interpreter PROPERTIES LABELS python)
endif()
