# One executable per *_test.cpp. Files named *_cl_test.cpp need an OpenCL device and carry the
# label "opencl"; the others carry "unit". Tests that render whole scenes or run the CLI are
# labelled by their file prefix: render_* -> "reference", cli_* -> "cli".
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

foreach(src ${MC_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE mc_test_support GTest::gtest_main)
    set(label unit)
    if(name MATCHES "_cl_test$")
        set(label opencl)
    elseif(name MATCHES "^cli_")
        set(label cli)
        add_dependencies(${name} vdbmarch)
    endif()
    # The program binary cache (device::ProgramCache) of the vdbmarch runs goes to the build
    # folder, never to the user's cache.
    gtest_discover_tests(${name} PROPERTIES LABELS ${label}
        ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/xdg-cache" DISCOVERY_TIMEOUT 60)
endforeach()
