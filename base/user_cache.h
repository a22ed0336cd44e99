// Where vdbmarch keeps what it learns on a machine (built programs, tuned paths): the user's
// cache folder, as the XDG base directory rules put it.
#pragma once

#include <cstdlib>
#include <string>

namespace vdbmarch {

/// $XDG_CACHE_HOME/vdbmarch, else $HOME/.cache/vdbmarch; empty when neither is set.
inline std::string userCacheFolder() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    if (xdg && *xdg)
        return std::string(xdg) + "/vdbmarch";
    const char* home = std::getenv("HOME");
    if (home && *home)
        return std::string(home) + "/.cache/vdbmarch";
    return "";
}

}  // namespace vdbmarch
