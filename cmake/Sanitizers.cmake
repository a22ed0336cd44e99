# mc_sanitizers: adds -fsanitize=... to every target that links it when MC_SANITIZE is set.
add_library(mc_sanitizers INTERFACE)
if(MC_SANITIZE)
    string(REPLACE ";" "," _mc_san "${MC_SANITIZE}")
    target_compile_options(mc_sanitizers INTERFACE -fsanitize=${_mc_san} -fno-omit-frame-pointer
        -fno-sanitize-recover=all)
    target_link_options(mc_sanitizers INTERFACE -fsanitize=${_mc_san})
endif()
