# mc_warnings: the warning flags every target of the project uses.
add_library(mc_warnings INTERFACE)
target_compile_options(mc_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
    -Wno-deprecated-declarations)
if(MC_WERROR)
    target_compile_options(mc_warnings INTERFACE -Werror)
endif()
