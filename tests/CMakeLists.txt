# GoogleTest suite: every tests/*Test.cpp is compiled into one binary; ctest sees each TEST.
find_package(GTest REQUIRED)
file(GLOB CHUTE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
add_executable(chute_tests ${CHUTE_TEST_SOURCES})
target_link_libraries(chute_tests PRIVATE chute_core GTest::gtest_main chute_warnings)
target_compile_definitions(chute_tests PRIVATE CHUTE_BINARY="$<TARGET_FILE:chute>")
add_dependencies(chute_tests chute)
include(GoogleTest)
gtest_discover_tests(chute_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
