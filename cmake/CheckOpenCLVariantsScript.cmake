# One syntax check of mc_check_opencl_variants (CheckOpenCLVariants.cmake), run with cmake -P:
#   -DCLANG=<clang> -DSOURCE=<cl> -DINCLUDE=<dir> -DOPTIONS=<a|b|...> -DSTAMP=<file>
#   -DWHERE=<variants file:line>
# Writes STAMP when the program compiles with OPTIONS.
string(REPLACE "|" ";" options "${OPTIONS}")
string(REPLACE ";" " " spelled "${options}")
# The same language as device/program.cpp builds (-cl-std=CL1.2). The OpenCL builtins are
# declared by clang itself (-fdeclare-opencl-builtins, with opencl-c-base.h from
# -finclude-default-header): the driver adds both from clang 13 on, passing them keeps older
# ones working and is harmless otherwise.
execute_process(
    COMMAND "${CLANG}" -x cl -cl-std=CL1.2 -fsyntax-only -Xclang -finclude-default-header
            -Xclang -fdeclare-opencl-builtins ${options} -I "${INCLUDE}" "${SOURCE}"
    RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    file(REMOVE "${STAMP}")
    message(FATAL_ERROR
            "The OpenCL program does not compile with the options of ${WHERE}:\n"
            "  ${spelled}\n"
            "(clang's messages are above; a render asking for this variant would fail to build its "
            "program)")
endif()
file(TOUCH "${STAMP}")
