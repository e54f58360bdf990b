# Compiles every compute shader in shaders/ to SPIR-V with glslangValidator and embeds the words in a
# static library, so that the raystack binary runs from any directory. The lookup function is declared in
# host/gpu/embedded_spirv.h.
#
#   raystack_embed_shaders(target shader_dir [BINDLESS_TEXTURES name...])
#
# Each shader named after BINDLESS_TEXTURES is compiled a second time with -DRS_BINDLESS_TEXTURES and
# embedded as <name>_bindless (docs/textures.md): that build declares the RuntimeDescriptorArray and
# non-uniform-indexing capabilities, which a device without descriptor indexing (Mesa 22.3's lavapipe) must
# never be given, so it is a separate module rather than a specialization of the first.
function(raystack_embed_shaders target shader_dir)
    cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "BINDLESS_TEXTURES")
    file(GLOB shaders CONFIGURE_DEPENDS ${shader_dir}/*.comp)
    set(gen_dir ${CMAKE_BINARY_DIR}/generated/shaders)
    file(MAKE_DIRECTORY ${gen_dir})
    set(sources)
    set(entries "")
    set(declarations "")
    set(builds)
    foreach(shader ${shaders})
        get_filename_component(name ${shader} NAME_WE)
        list(APPEND builds "${name}|${shader}|")
        if(name IN_LIST arg_BINDLESS_TEXTURES)
            list(APPEND builds "${name}_bindless|${shader}|-DRS_BINDLESS_TEXTURES")
        endif()
    endforeach()
    foreach(build ${builds})
        string(REPLACE "|" ";" parts "${build}")
        list(GET parts 0 name)
        list(GET parts 1 shader)
        list(LENGTH parts n)
        set(defines)
        if(n GREATER 2)
            list(GET parts 2 defines)
        endif()
        set(spv ${gen_dir}/${name}.spv)
        set(cpp ${gen_dir}/${name}.spv.cpp)
        add_custom_command(
            OUTPUT ${spv}
            COMMAND Vulkan::glslangValidator --target-env vulkan1.2 -I${shader_dir} ${defines} --depfile ${spv}.d
                    -o ${spv} ${shader}
            DEPENDS ${shader}
            DEPFILE ${spv}.d
            COMMENT "glslang: ${name}.comp"
            VERBATIM)
        add_custom_command(
            OUTPUT ${cpp}
            COMMAND ${CMAKE_COMMAND} -DINPUT=${spv} -DOUTPUT=${cpp} -DNAME=${name}
                    -P ${CMAKE_SOURCE_DIR}/cmake/spirv_to_cpp.cmake
            DEPENDS ${spv} ${CMAKE_SOURCE_DIR}/cmake/spirv_to_cpp.cmake
            VERBATIM)
        list(APPEND sources ${cpp})
        string(APPEND entries "    {\"${name}\", spirv_${name}, spirv_${name}_size},\n")
        string(APPEND declarations "extern const unsigned char spirv_${name}[];\nextern const std::size_t spirv_${name}_size;\n")
    endforeach()
    configure_file(${CMAKE_SOURCE_DIR}/cmake/embedded_spirv.cpp.in ${gen_dir}/embedded_spirv.cpp @ONLY)
    add_library(${target} STATIC ${sources} ${gen_dir}/embedded_spirv.cpp)
    target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR}/host)
endfunction()
