// The subcommands of the vdbmarch executable. Each parses its options, calls the libraries and
// returns an exit code (cli/exit_codes.h); errors propagate as exceptions to main().
#pragma once

namespace vdbmarch::cli {
int runRender(int argc, char** argv);
int runInfo(int argc, char** argv);
int runTune(int argc, char** argv);
int runBench(int argc, char** argv);
int runVersion(int argc, char** argv);
int runView(int argc, char** argv);
}  // namespace vdbmarch::cli
