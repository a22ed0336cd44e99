# The vdbmarch executable: option parsing and dispatch only.
add_executable(vdbmarch main.cpp options.cpp progress_bar.cpp render_command.cpp
    info_command.cpp scene_options.cpp tune_command.cpp bench_command.cpp version_command.cpp
    view_command.cpp)
target_include_directories(vdbmarch PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vdbmarch PRIVATE mc_tools mc_viewer mc_distributed mc_render mc_samples
    Boost::program_options mc_warnings
    mc_sanitizers OpenEXR::OpenEXR)
# Keep the executable at the top of the build folder: build/vdbmarch.
set_target_properties(vdbmarch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# `vdbmarch --version`: the version and commit, in a header only version_command.cpp includes.
include(VdbmarchVersion)
mc_git_commit(${PROJECT_SOURCE_DIR} MC_GIT_COMMIT)
mc_watch_git_head(${PROJECT_SOURCE_DIR})
configure_file(version_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/cli/version_info.h @ONLY)
target_include_directories(vdbmarch PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
