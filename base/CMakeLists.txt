# mc_base: the bottom of the include graph: the portability layer shared with the OpenCL
# program (headers only), the error types every library throws, the clock of the timings and
# the user's cache folder.
# It links nothing of ours.
add_library(mc_base STATIC
    errors.cpp)
add_library(vdbmarch::base ALIAS mc_base)

# Includes are written from the project root: #include "base/errors.h".
target_include_directories(mc_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mc_base PRIVATE mc_warnings mc_sanitizers)
