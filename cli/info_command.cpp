// vdbmarch info: what is in a .vdb file, and which OpenCL devices there are.
#include "base/errors.h"
#include "brick/brick.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "device/context.h"
#include "filters/filter.h"
#include "io/vdb_reader.h"

#include <boost/program_options.hpp>
#include <openvdb/tools/Count.h>

#include <iomanip>
#include <iostream>

namespace po = boost::program_options;

namespace vdbmarch::cli {

int runInfo(int argc, char** argv) {
    std::string input, filter;
    int brickSize{};
    po::options_description opts(
        "vdbmarch info [FILE.vdb] [options]\n\n"
        "Lists the grids of FILE.vdb, or the OpenCL devices.\n\nOptions");
    // clang-format off
    opts.add_options()
        ("help,h", "print this help and exit")
        ("devices", "list the OpenCL platforms and devices")
        ("brick", po::value(&brickSize)->default_value(brick::kDefaultBrickSize),
            "brick core edge in voxels for the brick memory estimate (a multiple of 8, 8 to "
            "512)")
        ("filter", po::value(&filter)->default_value("trilinear"),
            ("filter whose halo the brick memory estimate includes: " + filters::filterNames())
                .c_str());
    // clang-format on
    po::variables_map vm = parseWithInput(argc, argv, opts, input);
    if (vm.count("help")) {
        std::cout << opts;
        return kExitOk;
    }
    po::notify(vm);
    if (vm.count("devices")) {
        const std::vector<device::DeviceInfo> devices = device::listDevices();
        std::cout << "OpenCL devices:\n" << device::describeDevices(devices);
        if (devices.empty())
            return kExitNoDevice;
        if (input.empty())
            return kExitOk;
    }
    if (input.empty()) {
        MC_THROW(InputError,
                 "no input file (try 'vdbmarch info FILE.vdb' or 'vdbmarch info "
                 "--devices')");
    }
    const filters::FilterInfo& f = filters::parseFilter(filter);
    brick::validateLayout(brick::BrickLayout{brickSize, f.lo, f.hi});
    for (const io::GridSummary& g : io::listGrids(input)) {
        std::cout << "grid '" << g.name << "': " << g.valueType << ", " << g.gridClass << "\n";
        if (g.indexBBox.empty()) {
            std::cout << "  index bbox    empty (no active values)\n";
        } else {
            const openvdb::Coord dim = g.indexBBox.dim();
            std::cout << "  index bbox    " << g.indexBBox.min() << " .. " << g.indexBBox.max()
                      << " (" << dim.x() << " x " << dim.y() << " x " << dim.z() << " voxels)\n";
            std::cout << "  world bbox    " << g.worldBBox.min() << " .. " << g.worldBBox.max()
                      << "\n";
        }
        std::cout << "  voxel size    " << g.voxelSize << (g.uniformVoxels ? "" : " (not cubic)")
                  << "\n";
        std::cout << "  active        " << g.activeVoxels << " voxels, " << g.activeTiles
                  << " tiles, " << g.leafNodes << " leaves\n";
        std::cout << "  memory        " << std::fixed << std::setprecision(1)
                  << g.memoryBytes / 1048576.0 << " MiB as VDB\n";
        if (g.valueType == "float") {
            openvdb::FloatGrid::Ptr grid = io::readFloatGrid(input, g.name);
            const bool levelSet = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
            std::cout.unsetf(std::ios::fixed);
            std::cout << std::setprecision(6) << "  values        ";
            if (g.activeVoxels + g.activeTiles > 0) {
                const openvdb::math::MinMax<float> mm = openvdb::tools::minMax(grid->tree());
                std::cout << mm.min() << " .. " << mm.max() << " (active), ";
            }
            std::cout << "background " << grid->background();
            if (levelSet && g.voxelSize[0] > 0.0) {
                std::cout << " (narrow band half width " << grid->background() / g.voxelSize[0]
                          << " voxels)";
            }
            std::cout << "\n  renders as    "
                      << (levelSet ? "a surface: --mode iso at --isovalue 0"
                                   : "a volume: --mode dvr")
                      << " (default)\n"
                      << std::fixed << std::setprecision(1);
            const brick::BrickLayout layout = brick::anchoredLayout(*grid, brickSize, f.lo, f.hi);
            const brick::BrickSet set = brick::coverActiveTopology(*grid, layout);
            std::cout << "  bricks        " << set.keys.size() << " of " << brickSize
                      << "^3 + halo " << f.lo << "/" << f.hi << " (" << f.name
                      << "): " << set.keys.size() * layout.voxels() * 4 / 1048576.0 << " MiB\n";
        }
        std::cout.unsetf(std::ios::fixed);
    }
    return kExitOk;
}

}  // namespace vdbmarch::cli
