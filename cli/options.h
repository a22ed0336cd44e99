// Parsing of option values the CLI shares between subcommands ("x,y,z", "WxH", "lo,hi").
// Throws InputError naming the option and the expected form.
#pragma once

#include <openvdb/openvdb.h>

#include <string>
#include <utility>

namespace vdbmarch::cli {

openvdb::Vec3d parseVec3(const std::string& option, const std::string& text);
std::pair<int, int> parseResolution(const std::string& option, const std::string& text);
std::pair<double, double> parseRange(const std::string& option, const std::string& text);

}  // namespace vdbmarch::cli
