find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the project's scenes, Debian's assimp-testmodels and ../shared (skipped when absent) here.
set(test_definitions
    RAYSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RAYSTACK_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    RAYSTACK_BINARY="$<TARGET_FILE:raystack>")

function(raystack_test_binary name folder)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
    add_executable(${name} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp
        ${CMAKE_CURRENT_SOURCE_DIR}/support/test_scenes.cpp
        ${CMAKE_CURRENT_SOURCE_DIR}/support/image_compare.cpp
        ${CMAKE_CURRENT_SOURCE_DIR}/support/cli_expectations.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE ${test_definitions})
    target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARGN})
    add_dependencies(${name} raystack)
    # Every Vulkan instance a test creates has the validation layers on (synchronization validation
    # included), and any message they print fails the test.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "RAYSTACK_VALIDATE=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 600)
endfunction()

raystack_test_binary(rs_unit_tests unit rs_scene rs_bvh rs_image rs_reference rs_bench)
raystack_test_binary(rs_gpu_tests gpu rs_render rs_reference rs_bench)
raystack_test_binary(rs_cli_tests cli rs_scene rs_image)
# The viewer: headless tests of its parts, and window tests on an Xvfb server each test starts itself
# (skipped where Xvfb is not installed).
raystack_test_binary(rs_view_tests view rs_view nlohmann_json::nlohmann_json)
