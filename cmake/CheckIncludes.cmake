# Build-time check of the include graph: every folder includes only the folders below it, so
# the dependencies point one way (CMakeLists.txt). A violation fails the build and is named.
#
# mc_check_includes(TARGET <name> RULES <folder>=<allowed folders, comma-separated>...)
# adds <name> to ALL; it scans the .h/.cpp/.cl files of each folder for #include "x/..." and
# reruns when any of them changes.
set(_MC_INCLUDES_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/CheckIncludesScript.cmake")

function(mc_check_includes)
    cmake_parse_arguments(C "" "TARGET" "RULES" ${ARGN})
    set(files "")
    foreach(rule IN LISTS C_RULES)
        string(REGEX REPLACE "=.*" "" folder "${rule}")
        file(GLOB_RECURSE found CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/${folder}/*.h"
             "${PROJECT_SOURCE_DIR}/${folder}/*.cpp" "${PROJECT_SOURCE_DIR}/${folder}/*.cl")
        list(APPEND files ${found})
    endforeach()
    string(REPLACE ";" "|" rules "${C_RULES}")
    set(stamp "${CMAKE_CURRENT_BINARY_DIR}/${C_TARGET}.stamp")
    add_custom_command(
        OUTPUT "${stamp}"
        COMMAND ${CMAKE_COMMAND} "-DRULES=${rules}" -DROOT=${PROJECT_SOURCE_DIR}
                -DSTAMP=${stamp} -P "${_MC_INCLUDES_SCRIPT}"
        DEPENDS ${files} "${_MC_INCLUDES_SCRIPT}"
        COMMENT "Checking the include graph"
        VERBATIM)
    add_custom_target(${C_TARGET} ALL DEPENDS "${stamp}")
endfunction()
