cmake_minimum_required(VERSION 3.25)
project(raystack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RAYSTACK_BUILD_TESTS "Build the test suite" ON)
option(RAYSTACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(RAYSTACK_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Every dependency is a Debian package (tools/run installs them); nothing is vendored or downloaded.
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyexr REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# The viewer: GLFW for the window, Dear ImGui (Debian's build carries its GLFW and Vulkan backends).
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

include(cmake/EmbedShaders.cmake)

# Layers, bottom to top; each links only the ones below it.
function(raystack_library name folder)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/${folder}/*.cpp)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/shaders)
    target_link_libraries(${name} PUBLIC glm::glm ${ARGN})
endfunction()

raystack_library(rs_scene scene TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB)
raystack_library(rs_bvh bvh Threads::Threads)
raystack_library(rs_image image tinyexr::tinyexr PkgConfig::STB)
raystack_library(rs_gpu gpu Vulkan::Vulkan rs_shaders)
raystack_library(rs_packed packed rs_scene rs_bvh rs_image)
raystack_library(rs_reference reference rs_packed)
raystack_library(rs_render render rs_gpu rs_packed rs_image)
raystack_library(rs_view view rs_render PkgConfig::IMGUI glfw)
raystack_library(rs_bench bench rs_render nlohmann_json::nlohmann_json)
# Embree is the benchmark's CPU peer and optional: without it `raystack bench` runs alone and says so.
find_package(embree 3 QUIET)
if(embree_FOUND)
    target_link_libraries(rs_bench PRIVATE embree)
    target_compile_definitions(rs_bench PRIVATE RAYSTACK_HAVE_EMBREE)
endif()
target_compile_definitions(rs_bench PRIVATE RAYSTACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The integrators that sample textures get a second, bindless build each (docs/textures.md).
raystack_embed_shaders(rs_shaders ${CMAKE_SOURCE_DIR}/shaders BINDLESS_TEXTURES raycast whitted path)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/app/*.cpp)
add_executable(raystack ${app_sources})
target_link_libraries(raystack PRIVATE rs_render rs_reference rs_bench rs_view CLI11::CLI11)

if(RAYSTACK_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
