# GoogleTest suite: every tests/*Test.cpp is compiled into one binary; ctest sees each TEST.
find_package(GTest REQUIRED)
file(GLOB CHUTE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
list(FILTER CHUTE_TEST_SOURCES EXCLUDE REGEX "/QuickSweepTest\\.cpp$")
add_executable(chute_tests ${CHUTE_TEST_SOURCES})
target_link_libraries(chute_tests PRIVATE chute_app GTest::gtest_main chute_warnings)
target_compile_definitions(chute_tests PRIVATE CHUTE_BINARY="$<TARGET_FILE:chute>"
                                              CHUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(chute_tests chute)
include(GoogleTest)

# The settled pile of TestSystems.hpp, saved by the first test process of a build and continued
# by the others; removed whenever the target relinks, so a changed engine settles it anew.
function(chute_test_fixtures target)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures/${target})
  target_compile_definitions(${target} PRIVATE CHUTE_TEST_FIXTURE_DIR="${dir}")
  add_custom_command(TARGET ${target} POST_BUILD COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
endfunction()

chute_test_fixtures(chute_tests)
gtest_discover_tests(chute_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# The quick sweep as it stands (about 4 minutes alone on 2 cores, 9 under load): in the default
# suite, with room for a loaded machine.
add_executable(chute_quick_tests QuickSweepTest.cpp)
target_link_libraries(chute_quick_tests PRIVATE chute_app GTest::gtest_main chute_warnings)
target_compile_definitions(chute_quick_tests PRIVATE CHUTE_BINARY="$<TARGET_FILE:chute>"
                                              CHUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(chute_quick_tests chute)
chute_test_fixtures(chute_quick_tests)
gtest_discover_tests(chute_quick_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 2400)

# Long physics runs (minutes each): `ctest --test-dir build -L long`; the default suite leaves
# them out (tools/run-tests.sh runs `ctest -LE long`).
file(GLOB CHUTE_LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/long/*Test.cpp)
add_executable(chute_long_tests ${CHUTE_LONG_TEST_SOURCES})
target_link_libraries(chute_long_tests PRIVATE chute_app GTest::gtest_main chute_warnings)
chute_test_fixtures(chute_long_tests)
gtest_discover_tests(chute_long_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 3600 LABELS long)
add_subdirectory(python)
add_subdirectory(fuzz)
