# One executable per *_test.cpp. Files named *_cl_test.cpp need an OpenCL device and carry the
# label "opencl"; those named cli_* run the CLI and carry "cli"; the others carry "unit" (or
# "unit-sanitize", below).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB MC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB MC_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)

add_library(mc_test_support STATIC ${MC_TEST_SUPPORT})
target_include_directories(mc_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_test_support PUBLIC mc_all GTest::gtest mc_warnings mc_sanitizers)
target_compile_definitions(mc_test_support PUBLIC
    MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MC_VDBMARCH_EXE="$<TARGET_FILE:vdbmarch>")

# Until an executable is built, ctest knows its tests only as one placeholder of
# gtest_discover_tests, <name>_NOT_BUILT, which carries no label: `ctest -L unit` on a build
# that left the executable out would leave it out too, unseen. mc_label_placeholder gives the
# placeholder the executable's label, so a run that selects the label reports it "Not Run" and
# fails, and scripts/test_targets.py reads from the labels which executables a run needs before
# anything is built (scripts/sanitize.sh builds only those). It reads the placeholder's name
# and the discovered-tests file from the include file gtest_discover_tests has just written,
# and stops the configure if their form has changed.
function(mc_label_placeholder name label)
    get_property(includes DIRECTORY PROPERTY TEST_INCLUDE_FILES)
    list(GET includes -1 include_file)
    file(READ "${include_file}" text)
    if(text MATCHES "if\\(EXISTS \"([^\"]+_tests\\.cmake)\"\\)")
        set(tests_file "${CMAKE_MATCH_1}")
    endif()
    if(NOT tests_file MATCHES "/${name}\\[[0-9]+\\]_tests\\.cmake$")
        message(FATAL_ERROR "${include_file}: no discovered-tests file of ${name} in it "
                            "(gtest_discover_tests writes another form): see mc_label_placeholder")
    endif()
    if(NOT text MATCHES "add_test\\(${name}_NOT_BUILT ${name}_NOT_BUILT\\)")
        message(FATAL_ERROR "${include_file}: no placeholder ${name}_NOT_BUILT in it "
                            "(gtest_discover_tests writes another form): see mc_label_placeholder")
    endif()
    set(label_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_placeholder_label.cmake")
    file(WRITE "${label_file}"
        "if(NOT EXISTS \"${tests_file}\")\n"
        "  set_tests_properties(${name}_NOT_BUILT PROPERTIES LABELS ${label})\n"
        "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${label_file}")
endfunction()

# The test sources are compiled at -O1 in a Release build: at -O3 they are most of the build's
# time (OpenVDB's and GoogleTest's templates, instantiated in every test), while the code they
# test, the libraries, keeps the build type's flags (README, CI's time).
set(MC_TEST_OPTIMIZE $<$<CONFIG:Release>:-O1>)
target_compile_options(mc_test_support PRIVATE ${MC_TEST_OPTIMIZE})
# Its grids_*.cpp instantiate one OpenVDB grid type each (support/grids.h) for the grids the
# tests build by hand: never merged into one unit (scripts/sanitize.sh builds with unity on),
# so that they compile side by side, and under ASan and UBSan compiled without the sanitizers.
# That code is OpenVDB's Grid and Tree classes, not ours; instrumented, each type took more
# than a minute to compile, the slowest sources of that build (README, CI's time). Under TSan
# they stay instrumented: their parallel tree algorithms synchronise through TBB, which TSan
# must see (scripts/tsan.sh).
set_target_properties(mc_test_support PROPERTIES UNITY_BUILD OFF)
if(MC_SANITIZE AND NOT "thread" IN_LIST MC_SANITIZE)
    file(GLOB MC_TEST_GRIDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/grids_*.cpp)
    set_source_files_properties(${MC_TEST_GRIDS} PROPERTIES COMPILE_OPTIONS -fno-sanitize=all)
endif()

# The host-side tests that CI runs under the sanitizers beside the CLI tests (label
# "unit-sanitize", which `-L unit` selects too; .ci/run): those that take untrusted input (the
# fuzz corpus, the reader) and those that index bricks and their halos. The CLI tests run the instrumented binary through every
# stage; the other unit tests would add a build of their executables that CI's time does not
# leave (README, CI's time). scripts/sanitize.sh without a selection runs them all.
set(MC_SANITIZE_UNIT_TESTS fuzz_corpus_test io_vdb_reader_test brick_test brick_constant_test)

foreach(src ${MC_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${MC_TEST_OPTIMIZE})
    target_link_libraries(${name} PRIVATE mc_test_support GTest::gtest_main)
    set(label unit)
    if(name IN_LIST MC_SANITIZE_UNIT_TESTS)
        set(label unit-sanitize)
    endif()
    if(name MATCHES "_cl_test$")
        set(label opencl)
    elseif(name MATCHES "^cli_")
        set(label cli)
        add_dependencies(${name} vdbmarch)
    endif()
    if(name MATCHES "^viewer_")
        target_link_libraries(${name} PRIVATE mc_viewer PNG::PNG PkgConfig::HTTPLIB
            nlohmann_json::nlohmann_json)
        add_dependencies(${name} vdbmarch)
    endif()
    # The program binary cache (device::ProgramCache) of the vdbmarch runs goes to the build
    # folder, never to the user's cache.
    gtest_discover_tests(${name} PROPERTIES LABELS ${label}
        ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-cache" DISCOVERY_TIMEOUT 60)
    mc_label_placeholder(${name} ${label})
endforeach()

# The MPI tests run `mpirun` (found with MPI at configure time) and fail, never skip, when the
# build has no MPI or mpirun is missing.
target_compile_definitions(cli_mpi_test PRIVATE MC_TEST_HAVE_MPI=$<BOOL:${MC_MPI}>
    MC_MPIEXEC="${MPIEXEC_EXECUTABLE}")

# `vdbmarch view` in a real browser: Debian's chromium, headless, driven by python3-selenium.
# Debian installs selenium for its own interpreter, which a python3 earlier on PATH (a virtual
# environment's, pyenv's) does not see. The test fails, never skips, when either is missing.
find_program(MC_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MC_SYSTEM_PYTHON3)
    set(MC_SYSTEM_PYTHON3 python3)
endif()
add_test(NAME viewer_browser
    COMMAND ${MC_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_browser_test.py
        --vdbmarch $<TARGET_FILE:vdbmarch> --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer_browser PROPERTIES LABELS cli TIMEOUT 600)

# fuzz_corpus_test replays tests/fuzz/corpus through the fuzz targets' entry points: each
# target's source is compiled here (no libFuzzer) with its LLVMFuzzerTestOneInput renamed, so
# that both link into the one GoogleTest driver.
foreach(fuzz_target VdbFile:fuzz_vdb_file Options:fuzz_options)
    string(REPLACE ":" ";" fuzz_parts ${fuzz_target})
    list(GET fuzz_parts 0 fuzz_name)
    list(GET fuzz_parts 1 fuzz_source)
    add_library(mc_${fuzz_source}_entry OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${fuzz_source}.cpp)
    target_compile_definitions(mc_${fuzz_source}_entry PRIVATE
        LLVMFuzzerTestOneInput=mcFuzz${fuzz_name}OneInput)
    target_include_directories(mc_${fuzz_source}_entry PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(mc_${fuzz_source}_entry PRIVATE mc_all Boost::program_options
        mc_warnings mc_sanitizers)
    target_link_libraries(fuzz_corpus_test PRIVATE mc_${fuzz_source}_entry)
endforeach()
add_library(mc_fuzz_cli_options OBJECT ${PROJECT_SOURCE_DIR}/cli/options.cpp)
target_include_directories(mc_fuzz_cli_options PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_fuzz_cli_options PRIVATE mc_all Boost::program_options mc_warnings
    mc_sanitizers)
target_link_libraries(fuzz_corpus_test PRIVATE mc_fuzz_cli_options Boost::program_options)
