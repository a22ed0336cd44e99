# The git commit of the source tree, for `vdbmarch --version`: read at configure time, and the
# checkout's HEAD files are configure dependencies, so a commit or checkout re-runs the
# configure step and the commit the binary reports stays the one it was built from.
#
# As a script it prints the commit it finds for a folder (used by tests/cli_version_test.cpp):
#   cmake -DMC_COMMIT_OF=DIR -P cmake/VdbmarchVersion.cmake

# Sets out_var to the full hash of HEAD of the repository whose top is source_dir, or to
# "unknown" when there is none (a tarball, no git): a source tree unpacked inside some other
# checkout must not report that checkout's commit.
function(mc_git_commit source_dir out_var)
    set(commit "unknown")
    find_package(Git QUIET)
    if(GIT_FOUND)
        execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --show-toplevel
            WORKING_DIRECTORY "${source_dir}"
            OUTPUT_VARIABLE top RESULT_VARIABLE rc
            OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
        if(rc EQUAL 0)
            file(REAL_PATH "${top}" top)
            file(REAL_PATH "${source_dir}" source)
            if(top STREQUAL source)
                execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --verify HEAD
                    WORKING_DIRECTORY "${source_dir}"
                    OUTPUT_VARIABLE hash RESULT_VARIABLE rc
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
                if(rc EQUAL 0 AND hash MATCHES "^[0-9a-f]+$")
                    set(commit "${hash}")
                endif()
            endif()
        endif()
    endif()
    set(${out_var} "${commit}" PARENT_SCOPE)
endfunction()

# Re-runs the configure step when HEAD of the repository at source_dir moves.
function(mc_watch_git_head source_dir)
    find_package(Git QUIET)
    if(NOT GIT_FOUND)
        return()
    endif()
    execute_process(COMMAND "${GIT_EXECUTABLE}" symbolic-ref -q HEAD
        WORKING_DIRECTORY "${source_dir}"
        OUTPUT_VARIABLE ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    foreach(name HEAD logs/HEAD ${ref})
        execute_process(COMMAND "${GIT_EXECUTABLE}" rev-parse --path-format=absolute
                                --git-path "${name}"
            WORKING_DIRECTORY "${source_dir}"
            OUTPUT_VARIABLE path RESULT_VARIABLE rc
            OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
        if(rc EQUAL 0 AND EXISTS "${path}")
            set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${path}")
        endif()
    endforeach()
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND DEFINED MC_COMMIT_OF)
    mc_git_commit("${MC_COMMIT_OF}" commit)
    execute_process(COMMAND "${CMAKE_COMMAND}" -E echo "${commit}")
endif()
