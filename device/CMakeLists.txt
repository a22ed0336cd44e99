# mc_device: OpenCL devices, the embedded ray-casting program and the frame launcher.
set(MC_RAYCAST_CL_SOURCES
    ${PROJECT_SOURCE_DIR}/device/cl_compat.h
    ${PROJECT_SOURCE_DIR}/device/expm1_shared.h
    ${PROJECT_SOURCE_DIR}/filters/shading_params_shared.h
    ${PROJECT_SOURCE_DIR}/device/frame_shared.h
    ${PROJECT_SOURCE_DIR}/filters/filter_ids_shared.h
    ${PROJECT_SOURCE_DIR}/filters/separable_shared.h
    ${PROJECT_SOURCE_DIR}/filters/trilinear_shared.h
    ${PROJECT_SOURCE_DIR}/filters/catmull_rom_shared.h
    ${PROJECT_SOURCE_DIR}/filters/bspline_shared.h
    ${PROJECT_SOURCE_DIR}/filters/gradient_shared.h
    ${PROJECT_SOURCE_DIR}/filters/bilateral_shared.h
    ${PROJECT_SOURCE_DIR}/filters/transfer_shared.h
    ${PROJECT_SOURCE_DIR}/filters/ambient_occlusion_shared.h
    ${PROJECT_SOURCE_DIR}/filters/shading_shared.h
    ${PROJECT_SOURCE_DIR}/filters/surface_shared.h
    ${PROJECT_SOURCE_DIR}/filters/classify_shared.h
    ${PROJECT_SOURCE_DIR}/filters/filter_select_shared.h
    ${PROJECT_SOURCE_DIR}/device/kernels/raycast.cl)
set(MC_RAYCAST_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/raycast_cl.cpp)
mc_embed_opencl(OUTPUT ${MC_RAYCAST_EMBEDDED} NAME kRaycastCl SOURCES ${MC_RAYCAST_CL_SOURCES})

# Every program variant a render can build (kernels/variants.txt) is syntax-checked with clang
# at build time, so a kernel that does not compile fails the build without an OpenCL device.
# The embedded sources are every file the program includes, but for the include-only header.
include(CheckOpenCLVariants)
mc_check_opencl_variants(
    TARGET mc_kernel_variants
    SOURCE ${PROJECT_SOURCE_DIR}/device/kernels/raycast.cl
    VARIANTS ${PROJECT_SOURCE_DIR}/device/kernels/variants.txt
    INCLUDE ${PROJECT_SOURCE_DIR}
    DEPENDS ${MC_RAYCAST_CL_SOURCES} ${PROJECT_SOURCE_DIR}/filters/all_filters_shared.h)

add_library(mc_device STATIC context.cpp program.cpp raycaster.cpp ${MC_RAYCAST_EMBEDDED})
add_library(vdbmarch::device ALIAS mc_device)
target_include_directories(mc_device PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mc_device PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(mc_device PUBLIC mc_io mc_filters OpenCL::OpenCL PRIVATE mc_warnings mc_sanitizers)
