cmake_minimum_required(VERSION 3.21)
project(vdbmarch VERSION 0.1.0 LANGUAGES CXX)

# Volume ray-casting of OpenVDB grids with an explicit marching cache (Joensson et al. 2012).
# Libraries follow the folders; dependencies point one way:
#   cli -> (tools, viewer) -> render -> device -> (brick, filters) -> io -> base
#   cli -> distributed -> render (sort-last rendering over MPI)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No contraction of a * b + c into fma: the C++ reference shares the kernels' sample positions
# and compositing code (device/frame_shared.h), and the program is built without contraction
# too (#pragma OPENCL FP_CONTRACT OFF), so that every path gives the same bits on every host.
add_compile_options(-ffp-contract=off)

option(MC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MC_WERROR "Treat warnings as errors" OFF)
set(MC_SANITIZE "" CACHE STRING "Sanitizers, e.g. address;undefined")
option(MC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; scripts/fuzz.sh)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
# Debian ships OpenVDB's find module here rather than a config package.
foreach(dir /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB)
    if(EXISTS ${dir})
        list(APPEND CMAKE_MODULE_PATH ${dir})
    endif()
endforeach()

find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenCL REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Open MPI (Debian libopenmpi-dev) for `mpirun -n N vdbmarch render`: on when it is found.
# Only MPI's C interface is used: no C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
option(MC_MPI "Build sort-last rendering over MPI (distributed/)" ${MPI_CXX_FOUND})
if(MC_MPI AND NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "MC_MPI is on but MPI was not found (Debian: libopenmpi-dev openmpi-bin)")
endif()

include(Warnings)
include(Sanitizers)
include(EmbedOpenCL)

add_subdirectory(base)
add_subdirectory(io)
add_subdirectory(filters)
add_subdirectory(brick)
add_subdirectory(device)
add_subdirectory(render)
add_subdirectory(samples)
add_subdirectory(tools)
add_subdirectory(distributed)
add_subdirectory(viewer)
add_subdirectory(cli)

# The folders' include rules, checked at build time (cmake/CheckIncludes.cmake): base/ is the
# portability layer and the error types that every folder may include, and includes nothing of
# ours; nothing includes cli/.
include(CheckIncludes)
mc_check_includes(TARGET mc_include_rules RULES
    base=
    io=base
    filters=base
    brick=base,io,filters
    samples=base,io
    device=base,io,filters,brick
    render=base,io,filters,brick,device
    tools=base,io,filters,brick,device,render,samples
    distributed=base,io,filters,brick,device,render
    viewer=base,io,filters,brick,device,render)

# Everything a test or tool may link.
add_library(mc_all INTERFACE)
target_link_libraries(mc_all INTERFACE mc_render mc_device mc_brick mc_filters mc_io mc_samples mc_tools
    mc_distributed mc_base)

if(MC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(MC_FUZZ)
    add_subdirectory(tests/fuzz)
endif()
