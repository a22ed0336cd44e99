# Build-time syntax check of OpenCL program variants, so that a kernel which does not compile
# fails the build on a machine without an OpenCL device (the program itself is built only at
# run time, for the options a render asks for).
#
# mc_check_opencl_variants(TARGET <name> SOURCE <cl> VARIANTS <txt> INCLUDE <dir>
#                          [DEPENDS <files...>])
# adds <name> to ALL: one clang -fsyntax-only run per option set of <txt> (one a line; '#'
# starts a comment line), each with a stamp file, rerun when SOURCE or DEPENDS changes: DEPENDS
# names every file the program includes (no depfile: CMake would run one more process per
# variant to rewrite it). Options: MC_CHECK_KERNELS (ON) and MC_CLANG (the clang used; any
# clang reads OpenCL C).
option(MC_CHECK_KERNELS "Syntax-check every OpenCL program variant with clang at build time" ON)
set(_MC_CHECK_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/CheckOpenCLVariantsScript.cmake")

function(mc_check_opencl_variants)
    cmake_parse_arguments(C "" "TARGET;SOURCE;VARIANTS;INCLUDE" "DEPENDS" ${ARGN})
    if(NOT MC_CHECK_KERNELS)
        message(STATUS "OpenCL program variants: not syntax-checked (MC_CHECK_KERNELS is OFF)")
        return()
    endif()
    find_program(MC_CLANG NAMES clang clang-14 clang-15 clang-16
                 DOC "clang used to syntax-check the OpenCL program variants")
    if(NOT MC_CLANG)
        message(FATAL_ERROR
                "clang was not found. The build syntax-checks every OpenCL program variant of "
                "${C_VARIANTS} with clang (-x cl -fsyntax-only), so that a kernel that does not "
                "compile fails the build without an OpenCL device. Install it with "
                "scripts/setup.sh (Debian package 'clang'), point -DMC_CLANG=<path> at a clang, "
                "or configure with -DMC_CHECK_KERNELS=OFF to build without the check.")
    endif()

    get_filename_component(source "${C_SOURCE}" ABSOLUTE)
    get_filename_component(variants "${C_VARIANTS}" ABSOLUTE)
    get_filename_component(include "${C_INCLUDE}" ABSOLUTE)
    # A new or changed line reconfigures, which regenerates the checks.
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${variants}")
    file(STRINGS "${variants}" lines)
    set(dir "${CMAKE_CURRENT_BINARY_DIR}/${C_TARGET}")
    set(stamps "")
    set(names "")
    set(number 0)
    foreach(line IN LISTS lines)
        math(EXPR number "${number} + 1")
        string(STRIP "${line}" line)
        if(line STREQUAL "" OR line MATCHES "^#")
            continue()
        endif()
        # The stamp's name spells the options, so that a failure names its variant.
        string(REPLACE "-D MC_" "" name "${line}")
        string(REGEX REPLACE "[^A-Za-z0-9]+" "_" name "${name}")
        string(TOLOWER "${name}" name)
        if(name IN_LIST names)
            message(FATAL_ERROR "${variants}:${number}: option set listed twice: ${line}")
        endif()
        list(APPEND names "${name}")
        separate_arguments(options UNIX_COMMAND "${line}")
        string(REPLACE ";" "|" options "${options}")
        set(stamp "${dir}/${name}.stamp")
        add_custom_command(
            OUTPUT "${stamp}"
            COMMAND ${CMAKE_COMMAND} "-DCLANG=${MC_CLANG}" "-DSOURCE=${source}"
                    "-DINCLUDE=${include}" "-DOPTIONS=${options}" "-DSTAMP=${stamp}"
                    "-DWHERE=${variants}:${number}" -P "${_MC_CHECK_SCRIPT}"
            DEPENDS "${source}" ${C_DEPENDS} "${_MC_CHECK_SCRIPT}"
            COMMENT "OpenCL syntax check: ${line}"
            VERBATIM)
        list(APPEND stamps "${stamp}")
    endforeach()
    if(NOT stamps)
        message(FATAL_ERROR "${variants} lists no option set")
    endif()
    list(LENGTH stamps count)
    add_custom_target(${C_TARGET} ALL DEPENDS ${stamps})
    message(STATUS "OpenCL program variants: ${count} syntax-checked with ${MC_CLANG}")
endfunction()
