// Parsing of option values the CLI shares between subcommands ("x,y,z", "WxH", "lo,hi").
// Throws InputError naming the option and the expected form.
#pragma once

#include <boost/program_options.hpp>
#include <openvdb/openvdb.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::cli {

/// Parses a subcommand's options plus one optional positional input file (stored in `input`).
/// Does not notify: the caller checks --help first.
boost::program_options::variables_map parseWithInput(
    int argc,
    char** argv,
    const boost::program_options::options_description& options,
    std::string& input);

/// Prints a subcommand's options and the exit codes to stdout (for --help).
void printHelp(const boost::program_options::options_description& options);

openvdb::Vec3d parseVec3(const std::string& option, const std::string& text);
std::pair<int, int> parseResolution(const std::string& option, const std::string& text);
std::pair<double, double> parseRange(const std::string& option, const std::string& text);
/// "R,G,B", each a number from 0 to 1. `alternative` names another accepted value in the
/// message (the caller handles it), e.g. "none".
std::array<float, 3> parseColour(const std::string& option,
                                 const std::string& text,
                                 const std::string& alternative = "");
/// A memory size: a positive number with an optional binary suffix K, M, G or T (optionally
/// followed by B or iB), e.g. "256M", "1.5G", "1048576". Returns bytes.
std::uint64_t parseSize(const std::string& option, const std::string& text);

/// "a,b,c" -> its comma-separated items (none empty). Throws InputError naming the option.
std::vector<std::string> parseNameList(const std::string& option, const std::string& text);
/// "1,0.5,0.25" -> numbers; "8,16" with `whole` -> whole numbers only.
std::vector<double> parseNumberList(const std::string& option,
                                    const std::string& text,
                                    bool whole = false);

/// Reads a config file of `key = value` lines ('#' comments) with the options' names into
/// `vm`; values already given on the command line win. Throws InputError naming the file.
void storeConfigFile(const std::string& path,
                     const boost::program_options::options_description& options,
                     boost::program_options::variables_map& vm);

/// The tuned paths file (render/tuned_paths.h) of this user: $VDBMARCH_TUNED_PATHS when set
/// (set to nothing: none), else $XDG_CACHE_HOME/vdbmarch/tuned-paths.tsv, else
/// $HOME/.cache/vdbmarch/tuned-paths.tsv; empty when none of them is set.
std::string tunedPathsFile();

/// $VDBMARCH_PROGRAM_CACHE is "always": use the program cache also where the driver caches
/// programs itself (device::driverCachesPrograms; for tests and measurements).
bool programCacheAlways();

}  // namespace vdbmarch::cli
