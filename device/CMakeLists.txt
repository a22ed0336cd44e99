# mc_device: OpenCL devices, the embedded ray-casting program and the frame launcher.

# Every file the program may include, embedded under its path: the program's includes are
# expanded at run time from these (device/program.cpp), as from $MC_KERNEL_DIR.
file(GLOB MC_RAYCAST_CL_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/base/*.h
    ${PROJECT_SOURCE_DIR}/device/*_shared.h
    ${PROJECT_SOURCE_DIR}/filters/*_shared.h
    ${PROJECT_SOURCE_DIR}/device/kernels/*.cl)
set(MC_RAYCAST_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/raycast_cl.cpp)
mc_embed_opencl(OUTPUT ${MC_RAYCAST_EMBEDDED} NAME kProgramFiles FILES ${MC_RAYCAST_CL_SOURCES})

# Every program variant a render can build (kernels/variants.txt) is syntax-checked with clang
# at build time, so a kernel that does not compile fails the build without an OpenCL device;
# the test probes (kernels/probes.cl, a program of their own) with the same options.
include(CheckOpenCLVariants)
mc_check_opencl_variants(
    TARGET mc_kernel_variants
    SOURCE ${PROJECT_SOURCE_DIR}/device/kernels/raycast.cl
    VARIANTS ${PROJECT_SOURCE_DIR}/device/kernels/variants.txt
    INCLUDE ${PROJECT_SOURCE_DIR}
    DEPENDS ${MC_RAYCAST_CL_SOURCES})
mc_check_opencl_variants(
    TARGET mc_probe_variants
    SOURCE ${PROJECT_SOURCE_DIR}/device/kernels/probes.cl
    VARIANTS ${PROJECT_SOURCE_DIR}/device/kernels/variants.txt
    INCLUDE ${PROJECT_SOURCE_DIR}
    DEPENDS ${MC_RAYCAST_CL_SOURCES})

add_library(mc_device STATIC context.cpp program.cpp raycaster.cpp ${MC_RAYCAST_EMBEDDED})
add_library(vdbmarch::device ALIAS mc_device)
target_include_directories(mc_device PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mc_device PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(mc_device PUBLIC mc_io mc_filters OpenCL::OpenCL
                                PRIVATE TBB::tbb mc_warnings mc_sanitizers)
