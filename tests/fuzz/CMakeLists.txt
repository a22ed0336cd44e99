# libFuzzer targets (opt-in: -DMC_FUZZ=ON with clang; scripts/fuzz.sh builds and runs them).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MC_FUZZ=ON needs clang (configure with CXX=clang++)")
endif()

add_executable(fuzz_vdb_file fuzz_vdb_file.cpp)
target_link_libraries(fuzz_vdb_file PRIVATE mc_brick mc_io)

add_executable(fuzz_options fuzz_options.cpp ${PROJECT_SOURCE_DIR}/cli/options.cpp)
target_include_directories(fuzz_options PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_options PRIVATE mc_render Boost::program_options)

foreach(target fuzz_vdb_file fuzz_options)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Regenerates the seed files of corpus/vdb (they are kept in the repository).
add_executable(fuzz_make_corpus make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE OpenVDB::openvdb)
