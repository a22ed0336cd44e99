// `vdbmarch view`: an HTTP server with one page that renders a volume interactively on one
// Renderer (bricks stay resident between frames), through a FrameQueue (one frame at a time,
// the latest request of each client wins).
//
//   GET  /            the page (index.html, viewer.js, viewer.css: embedded, viewer/page.h)
//   GET  /info        JSON: grids, presets, filters, a grid's default camera and range (?grid=)
//   GET  /render      PNG of the view (viewer/params.h), statistics in X-Vdbmarch-Stats;
//                     204 when a newer request of the same client took its place
//   POST /save        renders the full image, writes view_NNNN.exr and .png into the save
//                     folder, JSON with the names and the `vdbmarch render` command
// A bad parameter gets 400 with a message. With a token, every request must carry it
// (`token=` in the query, the X-Vdbmarch-Token header, or the cookie the page sets), else 403.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch::viewer {

struct ServeOptions {
    std::string file;  ///< the volume (the only one read)
    std::string grid;  ///< the grid shown first; empty: the first float grid
    std::string bind = "127.0.0.1";
    int port = 8080;  ///< 0: any free port
    std::string token;
    std::string saveDir;                     ///< empty: saving is off
    std::vector<std::string> transferFiles;  ///< the only transfer files a request may name
    std::string device;
    std::uint64_t deviceMemory = 0;
    std::string tunedPaths;
    bool quiet = false;
};

/// Checks the options (InputError: a missing file, no float grid, a non-loopback bind without
/// a token, a save folder that is not a writable folder), opens the device, serves until
/// SIGINT or SIGTERM and returns. Prints the address on stdout once it listens.
void serve(const ServeOptions& options);

}  // namespace vdbmarch::viewer
