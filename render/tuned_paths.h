// The kernel path `vdbmarch tune --store` measured fastest, per device and filter program, so
// that `render --path auto` can use a measurement instead of the device rule (autoPath).
//
// The store is a text file of tab-separated lines
//   path  platform  device  device-version  program-options  note
// with '#' comments. An entry applies to the exact device (platform, name and version) and the
// exact program (FilterConfig::programOptions: filter, shading, occlusion, kernel layout); a
// changed program or driver simply finds no entry. Written atomically, one line per key.
#pragma once

#include "device/context.h"
#include "device/raycaster.h"
#include "filters/filter.h"

#include <optional>
#include <string>

namespace vdbmarch::render {

struct TunedPathKey {
    std::string platform, device, version, options;
};
TunedPathKey tunedPathKey(const device::DeviceInfo& info, const filters::FilterConfig& config);

/// The stored path for `key`, or empty when the file does not exist or holds no entry for it.
/// Throws InputError naming the file and line when the file cannot be read or a line is not an
/// entry (with what to do about it).
std::optional<device::Path> lookupTunedPath(const std::string& file, const TunedPathKey& key);

/// Throws as lookupTunedPath does when the file exists and is not a tuned paths file.
void checkTunedPaths(const std::string& file);

/// Adds or replaces the entry for `key` (other entries are kept), creating the file and its
/// folder if needed. `note` (tabs and newlines replaced) says what was measured. Throws
/// IoError when the file cannot be written and InputError when the existing one is corrupt
/// (it is left as it was).
void storeTunedPath(const std::string& file,
                    const TunedPathKey& key,
                    device::Path path,
                    const std::string& note);

}  // namespace vdbmarch::render
