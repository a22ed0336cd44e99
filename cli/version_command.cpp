// vdbmarch version (also `vdbmarch --version`): what a bug report needs to say about the build
// and the machine: this program's version and commit, and the versions of the libraries and
// OpenCL platforms it runs with.
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "cli/version_info.h"
#include "device/opencl.h"

#include <boost/program_options.hpp>
#include <openvdb/version.h>

#include <OpenEXRConfig.h>
#include <iostream>
#include <string>
#include <vector>

namespace po = boost::program_options;

namespace vdbmarch::cli {

namespace {

std::string trimmedInfo(std::string s) {
    // The C strings OpenCL returns may carry a trailing NUL.
    while (!s.empty() && (s.back() == '\0' || s.back() == ' '))
        s.pop_back();
    return s;
}

// One line per platform the ICD loader finds; a machine without one is a valid answer, not
// an error: the report is most needed where the device is missing.
void printOpenClPlatforms(std::ostream& out) {
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        platforms.clear();  // the loader reports "no platform" as an error
    }
    if (platforms.empty()) {
        out << "OpenCL    no OpenCL platform\n";
        return;
    }
    for (cl::Platform& p : platforms) {
        std::string name = "?", version = "?";
        try {
            name = trimmedInfo(p.getInfo<CL_PLATFORM_NAME>());
            version = trimmedInfo(p.getInfo<CL_PLATFORM_VERSION>());
        } catch (const cl::Error&) {
        }
        out << "OpenCL    " << name << ": " << version << "\n";
    }
}

}  // namespace

int runVersion(int argc, char** argv) {
    po::options_description opts(
        "vdbmarch version (or vdbmarch --version)\n\n"
        "Prints the version and git commit of vdbmarch, how it was built, and the versions "
        "of OpenVDB, OpenEXR and each OpenCL platform found (what a bug report needs). A "
        "machine without an OpenCL platform says so. The OpenVDB and OpenEXR versions are "
        "those of the headers it was built with.\n\nOptions");
    opts.add_options()("help,h", "print this help and exit");
    po::variables_map vm;
    // No positional arguments: a stray word is a usage error, not ignored.
    po::store(po::command_line_parser(argc, argv)
                  .options(opts)
                  .positional(po::positional_options_description())
                  .run(),
              vm);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);

    std::cout << "vdbmarch  " << MC_VERSION << " (commit " << MC_GIT_COMMIT << ")\n"
              << "build     " << MC_BUILD_TYPE << ", " << MC_COMPILER << "\n"
              << "OpenVDB   " << openvdb::getLibraryVersionString() << " (ABI "
              << OPENVDB_ABI_VERSION_NUMBER << ")\n"
              << "OpenEXR   " << OPENEXR_VERSION_STRING << "\n";
    printOpenClPlatforms(std::cout);
    return kExitOk;
}

}  // namespace vdbmarch::cli
