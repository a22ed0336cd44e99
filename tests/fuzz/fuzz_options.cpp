// libFuzzer target: the option-parsing path. The first input byte picks a parser, the rest is
// the option's text: parseVec3, parseResolution, parseRange (cli/options.cpp), or a command line
// (split at spaces) through parseWithInput with typed options, whose values then go through
// render::validateSettings (step, tile and brick sizes, cutoff, camera). InputError and Boost's
// option errors are the expected rejections; anything else is a finding.
#include "base/errors.h"
#include "cli/options.h"
#include "render/renderer.h"

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace po = boost::program_options;

namespace {
void parseCommandLine(const std::string& text) {
    std::vector<std::string> words{"render"};
    std::istringstream in(text);
    for (std::string w; in >> w;)
        words.push_back(w);
    std::vector<char*> argv;
    for (std::string& w : words)
        argv.push_back(w.data());
    double step = 1.0, cutoff = 1e-3, fov = 45.0;
    int brick = 32, tile = 8;
    std::string res = "64x64", range, translate;
    po::options_description options;
    options.add_options()("step", po::value(&step))("cutoff", po::value(&cutoff))(
        "fov", po::value(&fov))("brick", po::value(&brick))("tile", po::value(&tile))(
        "res", po::value(&res))("tf-range", po::value(&range))("translate", po::value(&translate));
    std::string input;
    po::variables_map vm =
        vdbmarch::cli::parseWithInput(static_cast<int>(argv.size()), argv.data(), options, input);
    po::notify(vm);
    vdbmarch::render::RenderSettings s;
    s.step = step;
    s.cutoff = cutoff;
    s.brickSize = brick;
    s.tile = tile;
    s.camera.fovDegrees = fov;
    const auto [w, h] = vdbmarch::cli::parseResolution("res", res);
    s.camera.width = w;
    s.camera.height = h;
    if (vm.count("tf-range"))
        s.tfRange = vdbmarch::cli::parseRange("tf-range", range);
    if (vm.count("translate"))
        s.camera.translate = vdbmarch::cli::parseVec3("translate", translate);
    vdbmarch::render::validateSettings(s);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0)
        return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        switch (data[0] % 4) {
            case 0:
                vdbmarch::cli::parseVec3("translate", text);
                break;
            case 1:
                vdbmarch::cli::parseResolution("res", text);
                break;
            case 2:
                vdbmarch::cli::parseRange("tf-range", text);
                break;
            default:
                parseCommandLine(text);
                break;
        }
    } catch (const vdbmarch::InputError&) {
    } catch (const po::error&) {
    }
    return 0;
}
