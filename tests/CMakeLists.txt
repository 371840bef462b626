# GoogleTest suite: every tests/*Test.cpp is compiled into one binary; ctest sees each TEST.
find_package(GTest REQUIRED)
file(GLOB CHUTE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
add_executable(chute_tests ${CHUTE_TEST_SOURCES})
target_link_libraries(chute_tests PRIVATE chute_core GTest::gtest_main chute_warnings)
target_compile_definitions(chute_tests PRIVATE CHUTE_BINARY="$<TARGET_FILE:chute>")
add_dependencies(chute_tests chute)
include(GoogleTest)
gtest_discover_tests(chute_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# Long physics runs (minutes each): `ctest --test-dir build -L long`; the default suite leaves
# them out (tools/run-tests.sh runs `ctest -LE long`).
file(GLOB CHUTE_LONG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/long/*Test.cpp)
add_executable(chute_long_tests ${CHUTE_LONG_TEST_SOURCES})
target_link_libraries(chute_long_tests PRIVATE chute_core GTest::gtest_main chute_warnings)
gtest_discover_tests(chute_long_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 3600 LABELS long)
