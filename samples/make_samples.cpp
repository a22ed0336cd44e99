// mc_make_samples <outdir> [--ml N]... [--sparse N]... [--seed S]
//
// Writes the synthetic grids of samples/synthetic.h as .vdb files (grid "density", fog volume):
//   marschner_lobb_<N>.vdb (one per --ml, default 64), fog_sphere.vdb (radius 32 voxels),
//   noise_cloud.vdb (128^3), sparse_scene.vdb (extent 256, 64 blobs), and sparse_<N>.vdb
//   (extent N, 64 blobs) per --sparse.
#include "base/errors.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"

#include <openvdb/io/File.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

int usage(const char* msg) {
    std::cerr << "mc_make_samples: " << msg << "\n"
              << "usage: mc_make_samples <outdir> [--ml N]... [--sparse N]... [--seed S]\n";
    return 2;
}

bool parseInt(const std::string& s, long lo, long hi, long& out) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < lo || v > hi)
        return false;
    out = v;
    return true;
}

void write(const std::filesystem::path& path, const openvdb::FloatGrid::Ptr& grid) {
    openvdb::io::File file(path.string());
    file.write({grid});
    file.close();
    std::cout << path.string() << ": " << grid->activeVoxelCount() << " active voxels\n";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage("missing output folder");
    const std::string first = argv[1];
    if (first == "--help" || first == "-h") {
        usage("writes synthetic test grids");
        return 0;
    }
    // An option where the folder belongs is a mistake, not a folder to create.
    if (first.rfind('-', 0) == 0)
        return usage(("the output folder comes first, not '" + first + "'").c_str());
    const std::filesystem::path outdir = first;
    std::vector<int> mlSizes, sparseSizes;
    std::uint32_t seed = 1;
    for (int i = 2; i < argc; ++i) {
        const std::string arg = argv[i];
        long v = 0;
        if (arg == "--ml" && i + 1 < argc) {
            if (!parseInt(argv[++i], 2, 2048, v))
                return usage("--ml takes an integer in [2, 2048]");
            mlSizes.push_back(static_cast<int>(v));
        } else if (arg == "--sparse" && i + 1 < argc) {
            if (!parseInt(argv[++i], 64, 1 << 20, v))
                return usage("--sparse takes an integer in [64, 1048576]");
            sparseSizes.push_back(static_cast<int>(v));
        } else if (arg == "--seed" && i + 1 < argc) {
            if (!parseInt(argv[++i], 0, 0xffffffffL, v))
                return usage("--seed takes an integer");
            seed = static_cast<std::uint32_t>(v);
        } else {
            return usage(("unknown argument '" + arg + "'").c_str());
        }
    }
    if (mlSizes.empty())
        mlSizes.push_back(64);

    try {
        vdbmarch::io::initialize();
        std::error_code ec;
        std::filesystem::create_directories(outdir, ec);
        if (!std::filesystem::is_directory(outdir)) {
            std::cerr << "mc_make_samples: cannot create '" << outdir.string() << "'\n";
            return 1;
        }
        using namespace vdbmarch::samples;
        for (int n : mlSizes) {
            write(outdir / ("marschner_lobb_" + std::to_string(n) + ".vdb"), makeMarschnerLobb(n));
        }
        write(outdir / "fog_sphere.vdb", makeFogSphere(32.0));
        write(outdir / "noise_cloud.vdb", makeNoiseCloud(128, seed));
        write(outdir / "sparse_scene.vdb", makeSparseScene(256, 64, seed));
        for (int n : sparseSizes) {
            write(outdir / ("sparse_" + std::to_string(n) + ".vdb"), makeSparseScene(n, 64, seed));
        }
    } catch (const vdbmarch::InputError& e) {
        std::cerr << "mc_make_samples: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "mc_make_samples: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
