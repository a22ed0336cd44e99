// vdbmarch view: options -> viewer::ServeOptions -> viewer::serve.
#include "base/errors.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "viewer/server.h"

#include <boost/program_options.hpp>

#include <iostream>

namespace po = boost::program_options;

namespace vdbmarch::cli {

int runView(int argc, char** argv) {
    viewer::ServeOptions o;
    std::string deviceMemory;
    std::vector<std::string> transferFiles;
    po::options_description opts(
        "vdbmarch view FILE.vdb [options]\n\n"
        "Serves a page that renders a float grid of FILE.vdb interactively: open the printed "
        "address in a browser (from another machine: ssh -L 8080:localhost:8080 HOST). Drag "
        "to orbit, shift-drag to pan, the wheel to zoom; R resets the view, X, Y and Z look "
        "along an axis (with shift: the opposite way), the arrows orbit in steps, W/S, A/D and "
        "Q/E step the camera along its axes. The page sets the transfer function, "
        "range, density scale, filter, mode, isovalue, step and shading; Save writes the view "
        "as EXR and PNG into --save-dir and shows the 'vdbmarch render' command that "
        "reproduces it bit for bit. Ctrl-C (SIGINT) or SIGTERM stops it.\n\nOptions");
    // clang-format off
    opts.add_options()
        ("help,h", "print this help and exit")
        ("grid", po::value(&o.grid), "grid shown first (default: the first float grid; the page "
            "lists the others)")
        ("port", po::value(&o.port)->default_value(8080), "TCP port (0: any free port, printed)")
        ("bind", po::value(&o.bind)->default_value("127.0.0.1"),
            "address to listen on; one other machines can reach (e.g. 0.0.0.0) needs --token")
        ("token", po::value(&o.token),
            "secret (letters, digits, '-', '_') every request must carry: open the page as "
            "http://HOST:PORT/?token=T")
        ("save-dir", po::value(&o.saveDir),
            "folder the page's Save writes view_NNNN.exr and .png into (never over an existing "
            "file; default: saving is off)")
        ("transfer-file", po::value(&transferFiles)->composing(),
            "a transfer function file the page may choose, by its file name (repeat for more; "
            "the presets are always there)")
        ("device", po::value(&o.device)->default_value(""),
            "OpenCL device: index or name substring (see 'vdbmarch info --devices')")
        ("device-memory", po::value(&deviceMemory),
            "device memory for the brick pool, frame buffers and work lists, e.g. 512M (default: "
            "3/4 of the device's memory); bricks stay resident between frames while it has room")
        ("quiet,q", "print only the address and errors");
    // clang-format on
    std::string input;
    po::variables_map vm = parseWithInput(argc, argv, opts, input);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);
    if (input.empty())
        MC_THROW(InputError, "no input file (vdbmarch view FILE.vdb)");
    o.file = input;
    o.transferFiles = transferFiles;
    if (vm.count("device-memory"))
        o.deviceMemory = parseSize("device-memory", deviceMemory);
    o.tunedPaths = tunedPathsFile();
    o.quiet = vm.count("quiet") > 0;
    viewer::serve(o);
    return kExitOk;
}

}  // namespace vdbmarch::cli
