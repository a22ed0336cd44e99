# Embeds the viewer's page (HTML, JavaScript, CSS) into the binary as the OpenCL program is
# (EmbedOpenCL.cmake): each file under its path relative to BASE.
#
# mc_embed_page(OUTPUT <cpp> BASE <folder> FILES <files...>) generates a .cpp that defines
# vdbmarch::viewer::kPageFiles and kPageFileCount (viewer/page.h).
set(_MC_EMBED_PAGE_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/EmbedPageScript.cmake")

function(mc_embed_page)
    cmake_parse_arguments(E "" "OUTPUT;BASE" "FILES" ${ARGN})
    string(REPLACE ";" "|" joined "${E_FILES}")
    add_custom_command(
        OUTPUT "${E_OUTPUT}"
        COMMAND ${CMAKE_COMMAND} -DOUT=${E_OUTPUT} "-DFILES=${joined}" -DBASE=${E_BASE}
                -P "${_MC_EMBED_PAGE_SCRIPT}"
        DEPENDS ${E_FILES} "${_MC_EMBED_PAGE_SCRIPT}"
        COMMENT "Embedding the viewer's page"
        VERBATIM)
endfunction()
