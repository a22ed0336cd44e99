# mc_tools: the tuning sweep (vdbmarch tune) and the accuracy benchmark (vdbmarch bench), built
# on render/: they call render::renderFrame and report; the CLI only parses their options.
add_library(mc_tools STATIC tune.cpp bench.cpp summary.cpp figure_text.cpp analytic_reference.cpp)
target_include_directories(mc_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_tools PUBLIC mc_render mc_samples TBB::tbb
    PRIVATE nlohmann_json::nlohmann_json mc_warnings mc_sanitizers)
