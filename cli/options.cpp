#include "cli/options.h"

#include "base/errors.h"
#include "base/user_cache.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace vdbmarch::cli {

namespace {
std::vector<double> parseNumbers(const std::string& option,
                                 const std::string& text,
                                 char sep,
                                 std::size_t count,
                                 const char* form) {
    std::vector<double> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t end = text.find(sep, start);
        const std::string part = text.substr(start, end == std::string::npos ? end : end - start);
        char* stop = nullptr;
        const double v = std::strtod(part.c_str(), &stop);
        if (part.empty() || stop != part.c_str() + part.size() || !std::isfinite(v)) {
            MC_THROW(InputError, "--", option, " '", text, "' is not of the form ", form);
        }
        out.push_back(v);
        if (end == std::string::npos)
            break;
        start = end + 1;
    }
    if (out.size() != count) {
        MC_THROW(InputError, "--", option, " '", text, "' is not of the form ", form);
    }
    return out;
}
}  // namespace

boost::program_options::variables_map parseWithInput(
    int argc,
    char** argv,
    const boost::program_options::options_description& options,
    std::string& input) {
    namespace po = boost::program_options;
    po::options_description hidden;
    hidden.add_options()("input", po::value(&input));
    po::options_description all;
    all.add(options).add(hidden);
    po::positional_options_description positional;
    positional.add("input", 1);
    po::variables_map vm;
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
    return vm;
}

openvdb::Vec3d parseVec3(const std::string& option, const std::string& text) {
    const std::vector<double> v = parseNumbers(option, text, ',', 3, "X,Y,Z");
    return openvdb::Vec3d(v[0], v[1], v[2]);
}

std::pair<int, int> parseResolution(const std::string& option, const std::string& text) {
    const std::vector<double> v = parseNumbers(option, text, 'x', 2, "WxH (e.g. 1920x1080)");
    for (double d : v) {
        if (d != std::floor(d) || d < 1 || d > 65536) {
            MC_THROW(InputError, "--", option, " '", text,
                     "': width and height must be whole numbers from 1 to 65536");
        }
    }
    return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

std::pair<double, double> parseRange(const std::string& option, const std::string& text) {
    const std::vector<double> v = parseNumbers(option, text, ',', 2, "LO,HI");
    if (!(v[1] > v[0]))
        MC_THROW(InputError, "--", option, " '", text, "': needs LO < HI");
    return {v[0], v[1]};
}

std::array<float, 3> parseColour(const std::string& option,
                                 const std::string& text,
                                 const std::string& alternative) {
    const std::string form =
        "R,G,B (each 0 to 1)" + (alternative.empty() ? "" : " or " + alternative);
    const std::vector<double> v = parseNumbers(option, text, ',', 3, form.c_str());
    for (double c : v) {
        if (!(c >= 0.0 && c <= 1.0))
            MC_THROW(InputError, "--", option, " '", text, "': R, G and B must lie in [0, 1]");
    }
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

void printHelp(const boost::program_options::options_description& options) {
    std::cout << options
              << "\nExit codes: 0 success, 1 run-time failure (I/O, device), 2 bad usage or "
                 "input, 3 no usable OpenCL device or kernel build failure.\n";
}

std::uint64_t parseSize(const std::string& option, const std::string& text) {
    auto bad = [&](const char* why) {
        MC_THROW(InputError, "--", option, " '", text, "': ", why,
                 " (a size such as 512M, 2G or 1048576)");
    };
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        bad("not a number");
    }
    if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0])))
        bad("not a number");
    std::string suffix = text.substr(used);
    for (char& c : suffix)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    double unit = 1.0;
    if (!suffix.empty() && std::string("KMGT").find(suffix[0]) != std::string::npos) {
        unit = std::pow(1024.0, 1 + std::string("KMGT").find(suffix[0]));
        suffix.erase(0, 1);
    }
    if (!(suffix.empty() || suffix == "B" || suffix == "IB"))
        bad("unknown unit");
    const double bytes = value * unit;
    if (!(bytes >= 1.0))
        bad("must be at least one byte");
    if (!(bytes < 1.8e19))
        bad("too large");
    return static_cast<std::uint64_t>(bytes);
}

std::vector<std::string> parseNameList(const std::string& option, const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t end = text.find(',', start);
        const std::string part = text.substr(start, end == std::string::npos ? end : end - start);
        if (part.empty())
            MC_THROW(InputError, "--", option, " '", text, "' has an empty item");
        out.push_back(part);
        if (end == std::string::npos)
            break;
        start = end + 1;
    }
    return out;
}

std::vector<double> parseNumberList(const std::string& option,
                                    const std::string& text,
                                    bool whole) {
    std::vector<double> out;
    for (const std::string& part : parseNameList(option, text)) {
        char* stop = nullptr;
        const double v = std::strtod(part.c_str(), &stop);
        if (stop != part.c_str() + part.size() || !std::isfinite(v) ||
            (whole && (v != std::floor(v) || std::abs(v) > 1e9))) {
            MC_THROW(InputError, "--", option, " '", text, "': '", part, "' is not ",
                     whole ? "a whole number" : "a number");
        }
        out.push_back(v);
    }
    return out;
}

void storeConfigFile(const std::string& path,
                     const boost::program_options::options_description& options,
                     boost::program_options::variables_map& vm) {
    namespace po = boost::program_options;
    std::ifstream in(path);
    if (!in)
        MC_THROW(InputError, "--config '", path, "' cannot be read");
    try {
        po::store(po::parse_config_file(in, options), vm);
    } catch (const po::error& e) {
        MC_THROW(InputError, "--config '", path, "': ", e.what());
    }
}

std::string tunedPathsFile() {
    if (const char* file = std::getenv("VDBMARCH_TUNED_PATHS"))
        return file;
    const std::string folder = userCacheFolder();
    return folder.empty() ? "" : folder + "/tuned-paths.tsv";
}

bool programCacheAlways() {
    const char* v = std::getenv("VDBMARCH_PROGRAM_CACHE");
    return v && std::string(v) == "always";
}

}  // namespace vdbmarch::cli
