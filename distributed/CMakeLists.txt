# mc_distributed: sort-last rendering over MPI (k-d tree domains, compositing in visibility
# order, collective errors). The k-d tree and the compositing are plain host code; the session
# calls MPI only where MC_MPI is on, and only under mpirun with more than one process.
add_library(mc_distributed STATIC kd_tree.cpp composite.cpp session.cpp)
add_library(vdbmarch::distributed ALIAS mc_distributed)
target_include_directories(mc_distributed PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_distributed PUBLIC mc_render
    PRIVATE nlohmann_json::nlohmann_json mc_warnings mc_sanitizers)
if(MC_MPI)
    target_link_libraries(mc_distributed PRIVATE MPI::MPI_CXX)
    target_compile_definitions(mc_distributed PRIVATE MC_HAVE_MPI=1)
else()
    target_compile_definitions(mc_distributed PRIVATE MC_HAVE_MPI=0)
endif()
