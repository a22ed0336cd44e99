# mc_render: cameras, transfer functions, frame geometry, a frame as plan, schedule and execute,
# and the C++ reference.
add_library(mc_render STATIC camera.cpp transfer_function.cpp frame.cpp plan.cpp schedule.cpp execute.cpp renderer.cpp modes.cpp
    reference_renderer.cpp stats.cpp turntable.cpp tuned_paths.cpp)
add_library(vdbmarch::render ALIAS mc_render)
target_include_directories(mc_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_render PUBLIC mc_device mc_brick mc_filters mc_io TBB::tbb
    PRIVATE nlohmann_json::nlohmann_json mc_warnings mc_sanitizers)
