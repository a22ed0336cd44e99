# Embeds the files of an OpenCL program into the binary, each under its path relative to the
# project root, so that the program's #include "..." lines are resolved at run time from the
# embedded files exactly as from a source tree (device/program.cpp): no hand-kept order.
#
# mc_embed_opencl(OUTPUT <cpp> NAME <symbol> FILES <files...>) generates a .cpp that defines
# `const vdbmarch::kernels::SourceFile <symbol>[]` and `const std::size_t <symbol>Count`.
set(_MC_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/EmbedOpenCLScript.cmake")

function(mc_embed_opencl)
    cmake_parse_arguments(E "" "OUTPUT;NAME" "FILES" ${ARGN})
    set(abs_files "")
    foreach(s ${E_FILES})
        get_filename_component(a "${s}" ABSOLUTE)
        list(APPEND abs_files "${a}")
    endforeach()
    string(REPLACE ";" "|" joined "${abs_files}")
    add_custom_command(
        OUTPUT "${E_OUTPUT}"
        COMMAND ${CMAKE_COMMAND} -DOUT=${E_OUTPUT} -DNAME=${E_NAME} "-DFILES=${joined}"
                -DROOT=${PROJECT_SOURCE_DIR} -P "${_MC_EMBED_SCRIPT}"
        DEPENDS ${abs_files} "${_MC_EMBED_SCRIPT}"
        COMMENT "Embedding OpenCL program ${E_NAME}"
        VERBATIM)
endfunction()
