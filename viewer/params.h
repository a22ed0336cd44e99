// What a request of the viewer's page may ask for, checked: the query parameters of /render and
// /save become render::RenderSettings, and a saved view becomes the `vdbmarch render` command
// that reproduces it. Host only (no OpenCL, no HTTP), so that tests check every rule directly.
#pragma once

#include "render/camera.h"
#include "render/plan.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace vdbmarch::viewer {

/// Query parameters as the HTTP library hands them over (a name may repeat).
using Query = std::multimap<std::string, std::string>;

/// What the command line fixed for the whole session: the only files a request may name.
struct Session {
    std::string file;                        ///< the volume, as an absolute path
    std::vector<std::string> grids;          ///< its float grids, in file order
    std::vector<std::string> transferFiles;  ///< transfer function files, absolute paths
    std::string device;                      ///< --device as given (empty: the default)
    std::string tunedPaths;                  ///< render::RenderSettings::tunedPaths
    std::uint64_t deviceMemory = 0;          ///< --device-memory; 0: the device's default
};

/// Limits of what a page may ask for: bounded so that one request cannot occupy the device
/// for minutes (a huge image, a tiny step) or ask for settings render rejects later.
constexpr int kMaxImageEdge = 4096;
constexpr int kMinImageEdge = 16;
constexpr double kMinViewStep = 0.1, kMaxViewStep = 8.0;
constexpr double kMaxDensityScale = 1e6;
/// Preview images are the full size divided by one of these.
constexpr int kMaxPreviewDivisor = 8;

/// A checked request.
struct ViewRequest {
    std::string grid;                 ///< one of Session::grids
    std::string transferLabel;        ///< the preset or the file's name as the page shows it
    render::RenderSettings settings;  ///< camera at the full size
    int divisor = 1;                  ///< the image is rendered at the full size / divisor
    std::string client;               ///< the page's id; a newer request of it supersedes
};

/// The name under which the page lists a transfer function file (its file name).
std::string transferLabel(const std::string& path);

/// Parses and checks the parameters of /render and /save. Throws InputError with a message
/// that names the parameter (the server answers 400 with it). Accepted (all optional):
///   grid=NAME  res=WxH  div=N  eye=X,Y,Z  lookat=X,Y,Z  up=X,Y,Z (eye and lookat together)
///   fov=DEG  transfer=PRESET|FILE-NAME  tfrange=LO,HI  density=S  filter=NAME
///   shading=auto|phong|none  mode=dvr|mip|iso  isovalue=V  step=S  client=ID  token=T
ViewRequest parseViewRequest(const Query& query, const Session& session);

/// The settings of the image actually rendered: the camera's size divided by `divisor`.
render::RenderSettings frameSettings(const ViewRequest& request);

/// The settings every request starts from (the defaults of `vdbmarch render` but a 960x540
/// image).
render::RenderSettings defaultSettings(const Session& session);

/// Quotes a word for a POSIX shell when it needs it.
std::string shellQuote(const std::string& word);

/// The `vdbmarch render` command that writes the image of `request` (full size) to `output`
/// bit for bit. `camera` is the request's camera resolved against the grid.
std::string renderCommand(const ViewRequest& request,
                          const Session& session,
                          const render::Camera& camera,
                          const std::string& output);

/// The first `view_NNNN` in `folder` with neither a .exr nor a .png of that name, as a path
/// without extension. Throws IoError when the folder holds 9999 of them.
std::string nextSaveStem(const std::string& folder);

/// True for addresses that only this machine can reach: 127.0.0.0/8, ::1, localhost.
bool isLoopback(const std::string& address);

/// Compares a token in time independent of where the strings differ.
bool tokensEqual(const std::string& a, const std::string& b);

}  // namespace vdbmarch::viewer
