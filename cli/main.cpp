// vdbmarch: one executable, one subcommand per job. Maps errors to the documented exit codes.
#include "base/errors.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "distributed/session.h"

#include <boost/program_options/errors.hpp>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <string>

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
};

const Command kCommands[] = {
    {"render", vdbmarch::cli::runRender, "render a VDB grid (or a built-in scene) to an image"},
    {"info", vdbmarch::cli::runInfo, "list the grids of a VDB file, or the OpenCL devices"},
    {"tune", vdbmarch::cli::runTune, "find the fastest brick size, tile size and path for a scene"},
    {"view", vdbmarch::cli::runView, "explore a VDB grid interactively in a web browser"},
    {"bench", vdbmarch::cli::runBench, "error against run time of each filter, path and step"},
    {"version", vdbmarch::cli::runVersion,
     "the version, commit and library versions (also: vdbmarch --version)"},
};

void usage(std::ostream& out) {
    out << "usage: vdbmarch <command> [options]\n\ncommands:\n";
    // Spaces, not tabs: the summaries line up whatever the terminal's tab stops.
    std::size_t width = 0;
    for (const Command& c : kCommands)
        width = std::max(width, std::strlen(c.name));
    for (const Command& c : kCommands)
        out << "  " << c.name << std::string(width + 2 - std::strlen(c.name), ' ') << c.summary
            << "\n";
    out << "\n'vdbmarch <command> --help' describes a command's options.\n"
           "Exit codes: 0 success, 1 run-time failure (I/O, device), 2 bad usage or input,\n"
           "3 no usable OpenCL device or kernel build failure.\n";
}

}  // namespace

int main(int argc, char** argv) {
    using namespace vdbmarch::cli;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        if (argc < 2)
            std::cerr << "vdbmarch: no command given\n";
        usage(argc < 2 ? std::cerr : std::cout);
        return argc < 2 ? kExitUsage : kExitOk;
    }
    const std::string name = std::strcmp(argv[1], "--version") ? argv[1] : "version";
    for (const Command& c : kCommands) {
        if (name != c.name)
            continue;
        const std::string prefix = "vdbmarch " + name + ": error: ";
        const std::string hint = "\nTry 'vdbmarch " + name + " --help'.\n";
        try {
            return c.run(argc - 1, argv + 1);
        } catch (const boost::program_options::error& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << hint;
            return kExitUsage;
        } catch (const vdbmarch::InputError& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << hint;
            return kExitUsage;
        } catch (const vdbmarch::NoDeviceError& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << "\n";
            return kExitNoDevice;
        } catch (const vdbmarch::IoError& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << "\n";
            return kExitRuntime;
        } catch (const vdbmarch::DeviceError& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << "\n";
            return kExitRuntime;
        } catch (const std::bad_alloc&) {
            vdbmarch::distributed::errorStream() << prefix << "out of host memory\n";
            return kExitRuntime;
        } catch (const std::exception& e) {
            vdbmarch::distributed::errorStream() << prefix << e.what() << "\n";
            return kExitRuntime;
        }
    }
    std::cerr << "vdbmarch: unknown command '" << name << "'\n";
    usage(std::cerr);
    return kExitUsage;
}
