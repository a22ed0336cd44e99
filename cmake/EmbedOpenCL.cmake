# Embeds OpenCL C sources into the binary as one string per program.
#
# mc_embed_opencl(OUTPUT <cpp> NAME <symbol> SOURCES <files...>) concatenates the files in order,
# drops project-local #include "..." lines (their text is already inlined) and puts a #line
# directive before each part so that build logs point at the real file. The generated .cpp
# defines `extern const char* const vdbmarch::kernels::<symbol>`.
set(_MC_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/EmbedOpenCLScript.cmake")

function(mc_embed_opencl)
    cmake_parse_arguments(E "" "OUTPUT;NAME" "SOURCES" ${ARGN})
    set(abs_sources "")
    foreach(s ${E_SOURCES})
        get_filename_component(a "${s}" ABSOLUTE)
        list(APPEND abs_sources "${a}")
    endforeach()
    string(REPLACE ";" "|" joined "${abs_sources}")
    add_custom_command(
        OUTPUT "${E_OUTPUT}"
        COMMAND ${CMAKE_COMMAND} -DOUT=${E_OUTPUT} -DNAME=${E_NAME} "-DSOURCES=${joined}"
                -DROOT=${PROJECT_SOURCE_DIR} -P "${_MC_EMBED_SCRIPT}"
        DEPENDS ${abs_sources} "${_MC_EMBED_SCRIPT}"
        COMMENT "Embedding OpenCL program ${E_NAME}"
        VERBATIM)
endfunction()
