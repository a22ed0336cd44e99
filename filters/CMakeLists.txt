# mc_filters: the filter table and the C++ reference evaluation of the shared filter sources.
add_library(mc_filters STATIC filter.cpp)
add_library(vdbmarch::filters ALIAS mc_filters)
target_include_directories(mc_filters PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_filters PUBLIC mc_base PRIVATE mc_warnings mc_sanitizers)
