# mc_io: reading .vdb files and writing images. It links only mc_base, and every other library
# may link it.
add_library(mc_io STATIC
    vdb_reader.cpp
    vdb_precheck.cpp
    image.cpp
    atomic_file.cpp
    grid_source.cpp)
add_library(vdbmarch::io ALIAS mc_io)

# Includes are written from the project root: #include "io/vdb_reader.h".
target_include_directories(mc_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mc_io
    PUBLIC mc_base OpenVDB::openvdb TBB::tbb
    PRIVATE OpenEXR::OpenEXR PNG::PNG mc_warnings mc_sanitizers)
