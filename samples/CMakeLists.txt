# mc_samples: synthetic grids with known answers (tests, benchmarks, the built-in scene).
add_library(mc_samples STATIC synthetic.cpp)
add_library(vdbmarch::samples ALIAS mc_samples)
target_include_directories(mc_samples PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mc_samples
    PUBLIC mc_io TBB::tbb
    PRIVATE mc_warnings mc_sanitizers)

# mc_make_samples <outdir> [--ml N]...: writes the synthetic grids as .vdb files.
add_executable(mc_make_samples make_samples.cpp)
target_link_libraries(mc_make_samples PRIVATE mc_samples mc_warnings mc_sanitizers)
