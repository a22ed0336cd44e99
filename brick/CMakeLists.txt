# mc_brick: covering the active topology with bricks, extracting them, front-to-back layers.
add_library(mc_brick STATIC brick.cpp order.cpp slot_cache.cpp)
add_library(vdbmarch::brick ALIAS mc_brick)
target_include_directories(mc_brick PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_brick PUBLIC mc_io OpenVDB::openvdb TBB::tbb PRIVATE mc_warnings mc_sanitizers)
