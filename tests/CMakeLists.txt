find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the project's scenes, Debian's assimp-testmodels and ../shared (skipped when absent) here.
set(test_definitions
    RAYSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RAYSTACK_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    RAYSTACK_BINARY="$<TARGET_FILE:raystack>")

# Every Vulkan instance a test creates has the validation layers on (synchronization validation
# included), and any message they print fails the test. Under the sanitize preset a sanitizer report
# fails the test too (docs/sanitizers.md); the suppressions cover leaks inside the Vulkan driver
# (lavapipe, its LLVM) and the validation layer only.
set(test_environment RAYSTACK_VALIDATE=1 XDG_RUNTIME_DIR=/tmp)
if(RAYSTACK_SANITIZE)
    # The Vulkan loader unloads the driver and the layer at vkDestroyInstance, before LeakSanitizer's report
    # at exit, which then cannot name their frames (and no suppression can match them). Preloading them
    # keeps them mapped; ASan's check that its runtime comes first among the libraries would refuse that.
    set(preload "")
    foreach(library libvulkan_lvp.so libVkLayer_khronos_validation.so)
        find_library(path_${library} NAMES ${library})
        if(path_${library})
            list(APPEND preload ${path_${library}})
        endif()
    endforeach()
    list(JOIN preload ":" preload)
    list(APPEND test_environment
        ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0
        LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tools/sanitizers/lsan.supp:print_suppressions=0
        UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
        LD_PRELOAD=${preload})
endif()

# One binary per folder; its tests carry the folder's name as a ctest label (ctest -L corpus).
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
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder} TIMEOUT 600)
    # gtest_discover_tests flattens a list-valued property into its PROPERTIES list (CMake 3.25), which
    # would keep only the first variable; a ctest script run after the discovered tests sets the list.
    set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cmake")
    file(CONFIGURE OUTPUT "${script}" @ONLY CONTENT
        "if(DEFINED @name@_TESTS)\n  set_tests_properties(\${@name@_TESTS} PROPERTIES ENVIRONMENT [==[@test_environment@]==])\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

raystack_test_binary(rs_unit_tests unit rs_scene rs_bvh rs_image rs_reference rs_bench)
raystack_test_binary(rs_gpu_tests gpu rs_render rs_reference rs_bench)
raystack_test_binary(rs_cli_tests cli rs_scene rs_image rs_bvh)
# Every glTF file of Debian's assimp-testmodels through the raystack binary; CI runs it under the
# sanitize preset as well (the sanitize-corpus presets build only raystack and this binary).
raystack_test_binary(rs_corpus_tests corpus rs_scene rs_image)
# The viewer: headless tests of its parts, and window tests on an Xvfb server each test starts itself
# (skipped where Xvfb is not installed).
raystack_test_binary(rs_view_tests view rs_view nlohmann_json::nlohmann_json)
