#include "viewer/server.h"

#include "base/clock.h"
#include "base/errors.h"
#include "device/context.h"
#include "device/program.h"
#include "filters/filter.h"
#include "io/atomic_file.h"
#include "io/grid_source.h"
#include "io/image.h"
#include "io/vdb_reader.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/renderer.h"
#include "render/transfer_function.h"
#include "viewer/frame_queue.h"
#include "viewer/page.h"
#include "viewer/params.h"
#include "viewer/png_encode.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <httplib.h>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <pthread.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

namespace vdbmarch::viewer {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// The background of `vdbmarch render`'s PNG previews, so that a saved .png is what the page
// showed.
const io::Rgb kBackground = {0.1f, 0.1f, 0.1f};

// Handler threads: each waiting request holds one (a client has at most two: the frame being
// rendered and the one queued behind it), and so does each idle keep-alive connection until
// its timeout; the library's default of max(8, cores - 1) is too few for two browsers.
constexpr std::size_t kHandlerThreads = 32;

json vec(const openvdb::Vec3d& v) {
    return json::array({v.x(), v.y(), v.z()});
}

// A grid of the file with what the page needs to start: loaded once, kept for the session.
struct LoadedGrid {
    explicit LoadedGrid(openvdb::FloatGrid::Ptr grid) : source(std::move(grid)) {}
    io::GridSource source;
    openvdb::BBoxd bounds;
    double lo = 0.0, hi = 1.0;  ///< the presets' default range over this grid
    bool levelSet = false;
};

class Viewer {
  public:
    Viewer(const ServeOptions& options, Session session)
        : mOptions(options),
          mSession(std::move(session)),
          mContext(options.device),
          mPrograms(mContext),
          mRenderer(mContext, mPrograms) {}

    void install(httplib::Server& server);
    FrameQueue& queue() { return mQueue; }
    const device::DeviceInfo& deviceInfo() const { return mContext.info(); }

  private:
    // Only inside a queue job: the grids and the renderer are the worker's.
    LoadedGrid& grid(const std::string& name);
    bool authorised(const httplib::Request& req, httplib::Response& res) const;
    void info(const httplib::Request& req, httplib::Response& res);
    void renderView(const httplib::Request& req, httplib::Response& res);
    void save(const httplib::Request& req, httplib::Response& res);
    std::pair<std::string, std::string> writeSaved(const io::Image& image);

    ServeOptions mOptions;
    Session mSession;
    device::Context mContext;
    device::ProgramCache mPrograms;
    render::Renderer mRenderer;
    std::map<std::string, std::unique_ptr<LoadedGrid>> mGrids;
    std::atomic<std::uint64_t> mJobIds{0};
    // Last: destroyed first, so that its worker stops before what its jobs use.
    FrameQueue mQueue;
};

constexpr const char* kTokenCookie = "vdbmarch_token";

// The value of the token cookie in a Cookie header ("a=1; vdbmarch_token=T"), or "".
std::string cookieToken(const std::string& header) {
    std::size_t start = 0;
    while (start < header.size()) {
        std::size_t end = header.find(';', start);
        if (end == std::string::npos)
            end = header.size();
        std::string item = header.substr(start, end - start);
        item.erase(0, item.find_first_not_of(' '));
        const std::string prefix = std::string(kTokenCookie) + "=";
        if (item.compare(0, prefix.size(), prefix) == 0)
            return item.substr(prefix.size());
        start = end + 1;
    }
    return "";
}

void sendText(httplib::Response& res, int status, const std::string& text) {
    res.status = status;
    res.set_content(text + "\n", "text/plain; charset=utf-8");
}

// Every handler's errors as HTTP answers: bad input is the client's (400), the rest ours (500).
template <typename F>
void guarded(httplib::Response& res, F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        sendText(res, 400, e.what());
    } catch (const std::bad_alloc&) {
        sendText(res, 500, "out of host memory");
    } catch (const std::exception& e) {
        sendText(res, 500, e.what());
    }
}

LoadedGrid& Viewer::grid(const std::string& name) {
    auto it = mGrids.find(name);
    if (it != mGrids.end())
        return *it->second;
    auto g = std::make_unique<LoadedGrid>(io::readFloatGrid(mSession.file, name));
    const openvdb::FloatGrid& fg = g->source.grid();
    g->bounds = render::worldBounds(fg.transform(), fg.evalActiveVoxelBoundingBox());
    const render::TransferFunction tf =
        render::resolveTransferFunction(defaultSettings(mSession), fg);
    g->lo = tf.lo;
    g->hi = tf.hi;
    g->levelSet = fg.getGridClass() == openvdb::GRID_LEVEL_SET;
    return *mGrids.emplace(name, std::move(g)).first->second;
}

bool Viewer::authorised(const httplib::Request& req, httplib::Response& res) const {
    if (!mOptions.token.empty()) {
        // The page's own requests carry the header; what the browser loads by itself (the
        // script, the style sheet) carries the cookie set with the page.
        std::string given = req.get_header_value("X-Vdbmarch-Token");
        if (given.empty())
            given = req.get_param_value("token");
        if (given.empty())
            given = cookieToken(req.get_header_value("Cookie"));
        if (!tokensEqual(given, mOptions.token)) {
            sendText(res, 403, "missing or wrong token (add ?token=... to the address)");
            return false;
        }
        return true;
    }
    // Loopback without a token: a page of another site that a browser on this machine opens
    // must not reach the viewer by pointing its own host name at 127.0.0.1. Only loopback
    // names pass (any port: an ssh tunnel may forward another one).
    std::string host = req.get_header_value("Host");
    if (!host.empty() && host.front() == '[') {
        host = host.substr(0, host.find(']') + 1);
    } else {
        host = host.substr(0, host.find(':'));
    }
    if (!isLoopback(host)) {
        sendText(res, 403, "host '" + host + "' is not a loopback address (use --token)");
        return false;
    }
    return true;
}

void Viewer::info(const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
        std::string name = mSession.grids.front();
        for (const auto& [key, value] : req.params) {
            if (key == "grid")
                name = value;
            else if (key != "token" && key != "client")
                MC_THROW(InputError, "unknown parameter '", key, "'");
        }
        if (std::find(mSession.grids.begin(), mSession.grids.end(), name) == mSession.grids.end())
            MC_THROW(InputError, "parameter 'grid': the file has no float grid '", name, "'");
        json j;
        const auto outcome = mQueue.run("#" + std::to_string(++mJobIds), [&] {
            LoadedGrid& g = grid(name);
            const render::RenderSettings s = defaultSettings(mSession);
            const render::Camera camera = render::resolveCamera(s.camera, g.bounds);
            j["grid"] = name;
            j["camera"] = {{"eye", vec(camera.eye)},
                           {"lookat", vec(g.bounds.getCenter())},
                           {"up", vec(s.camera.up)},
                           {"fov", s.camera.fovDegrees}};
            j["range"] = {g.lo, g.hi};
            j["levelSet"] = g.levelSet;
            j["bounds"] = {vec(g.bounds.min()), vec(g.bounds.max())};
        });
        if (outcome != FrameQueue::Outcome::Done)
            return sendText(res, 503, "the viewer is stopping");
        j["file"] = fs::path(mSession.file).filename().string();
        j["grids"] = mSession.grids;
        j["presets"] = render::transferPresets();
        json files = json::array();
        for (const std::string& f : mSession.transferFiles)
            files.push_back(transferLabel(f));
        j["transferFiles"] = files;
        json filterNames = json::array();
        for (const filters::FilterInfo& f : filters::allFilters())
            filterNames.push_back(f.name);
        j["filters"] = filterNames;
        const render::RenderSettings s = defaultSettings(mSession);
        j["defaults"] = {
            {"res", std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height)},
            {"transfer", s.transfer},
            {"density", s.densityScale},
            {"filter", filters::filterInfo(s.filter).name},
            {"step", s.step}};
        j["limits"] = {{"minEdge", kMinImageEdge},       {"maxEdge", kMaxImageEdge},
                       {"minStep", kMinViewStep},        {"maxStep", kMaxViewStep},
                       {"maxDensity", kMaxDensityScale}, {"maxDiv", kMaxPreviewDivisor}};
        j["device"] = mContext.info().name;
        j["deviceMemory"] = render::deviceMemoryBudget(mSession.deviceMemory, mContext.info());
        j["save"] = !mOptions.saveDir.empty();
        res.set_content(j.dump(), "application/json");
    });
}

void Viewer::renderView(const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
        const auto received = Clock::now();
        const ViewRequest view = parseViewRequest(req.params, mSession);
        io::Image image;
        render::RenderStats stats;
        double waited = 0.0;
        const auto outcome = mQueue.run(view.client, [&] {
            waited = secondsSince(received);
            LoadedGrid& g = grid(view.grid);
            image = mRenderer.render(g.source, frameSettings(view), stats);
        });
        if (outcome == FrameQueue::Outcome::Superseded) {
            res.status = 204;
            return;
        }
        if (outcome == FrameQueue::Outcome::Stopped)
            return sendText(res, 503, "the viewer is stopping");
        const auto encodeStart = Clock::now();
        std::string png = encodePng(image, kBackground);
        const json j = {{"width", image.width},
                        {"height", image.height},
                        {"div", view.divisor},
                        {"seconds", stats.renderSeconds},
                        {"kernelSeconds", stats.kernelSeconds},
                        {"waitSeconds", waited},
                        {"encodeSeconds", secondsSince(encodeStart)},
                        {"path", stats.path},
                        {"samples", stats.samples},
                        {"bricksRendered", stats.bricksRendered},
                        {"bricksUploaded", stats.bricksUploaded},
                        {"bricksReused", stats.bricksReused},
                        {"bytesUploaded", stats.bytesUploaded},
                        {"poolSlots", stats.poolSlots},
                        {"peakPoolBytes", stats.peakPoolBytes},
                        {"deviceBudgetBytes", stats.deviceBudgetBytes}};
        res.set_header("X-Vdbmarch-Stats", j.dump());
        res.set_content(png, "image/png");
    });
}

// Writes the image as view_NNNN.exr and .png, never over a file that exists: each goes to a
// temporary name first and is then hard-linked to its name, which fails rather than replace.
std::pair<std::string, std::string> Viewer::writeSaved(const io::Image& image) {
    for (int attempt = 0; attempt < 16; ++attempt) {
        const std::string stem = nextSaveStem(mOptions.saveDir);
        // Per process: two viewers may share a save folder.
        const std::string tmp =
            (fs::path(mOptions.saveDir) / (".vdbmarch-view-" + std::to_string(::getpid())))
                .string();
        const std::string names[2] = {stem + ".exr", stem + ".png"};
        io::WriteOptions options;
        options.background = kBackground;
        std::error_code ec;
        fs::remove(tmp + ".exr", ec);
        fs::remove(tmp + ".png", ec);
        io::writeImage(tmp + ".exr", image, options);
        io::writeImage(tmp + ".png", image, options);
        bool placed = true;
        for (int i = 0; i < 2 && placed; ++i) {
            fs::create_hard_link(tmp + (i ? ".png" : ".exr"), names[i], ec);
            if (ec) {
                placed = false;
                if (i == 1)
                    fs::remove(names[0]);  // ours: linked a moment ago
            }
        }
        fs::remove(tmp + ".exr", ec);
        fs::remove(tmp + ".png", ec);
        if (placed)
            return {names[0], names[1]};
        // Another program took the name meanwhile (or links are not possible there).
        if (!fs::exists(names[0]) && !fs::exists(names[1]))
            MC_THROW(IoError, "cannot create files in the save folder ", mOptions.saveDir);
    }
    MC_THROW(IoError, "could not find a free name in the save folder ", mOptions.saveDir);
}

void Viewer::save(const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
        ViewRequest view = parseViewRequest(req.params, mSession);
        if (mOptions.saveDir.empty())
            MC_THROW(InputError, "saving is off: start the viewer with --save-dir FOLDER");
        view.divisor = 1;
        json j;
        // A save is a job of its own client: a frame of the page never supersedes it.
        const auto outcome = mQueue.run("#" + std::to_string(++mJobIds), [&] {
            LoadedGrid& g = grid(view.grid);
            render::RenderStats stats;
            io::Image image = mRenderer.render(g.source, frameSettings(view), stats);
            // As `vdbmarch render` records its input, so that the EXR headers agree.
            image.attributes["vdbmarch:input"] = mSession.file;
            const auto [exr, png] = writeSaved(image);
            const render::Camera camera = render::resolveCamera(view.settings.camera, g.bounds);
            j["exr"] = exr;
            j["png"] = png;
            j["command"] = renderCommand(view, mSession, camera, exr);
        });
        if (outcome != FrameQueue::Outcome::Done)
            return sendText(res, 503, "the viewer is stopping");
        res.set_content(j.dump(), "application/json");
    });
}

const char* contentType(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".html")
        return "text/html; charset=utf-8";
    if (ext == ".js")
        return "text/javascript; charset=utf-8";
    if (ext == ".css")
        return "text/css; charset=utf-8";
    if (ext == ".svg")
        return "image/svg+xml";
    return "application/octet-stream";
}

void Viewer::install(httplib::Server& server) {
    server.set_default_headers({
        {"Cache-Control", "no-store"},
        {"X-Content-Type-Options", "nosniff"},
        {"Referrer-Policy", "no-referrer"},
        // Nothing from elsewhere: the page, its script and its images come from this server.
        {"Content-Security-Policy",
         "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob:; "
         "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'"},
    });
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        return authorised(req, res) ? httplib::Server::HandlerResponse::Unhandled
                                    : httplib::Server::HandlerResponse::Handled;
    });
    for (std::size_t i = 0; i < kPageFileCount; ++i) {
        const PageFile& f = kPageFiles[i];
        auto serveFile = [f, this](const httplib::Request&, httplib::Response& res) {
            res.set_content(f.text, contentType(f.path));
            // Only after the token check: the browser sends it back with what the page loads,
            // and never with a request another site makes (SameSite=Strict).
            if (!mOptions.token.empty()) {
                res.set_header("Set-Cookie", std::string(kTokenCookie) + "=" + mOptions.token +
                                                 "; Path=/; HttpOnly; SameSite=Strict");
            }
        };
        server.Get("/" + std::string(f.path), serveFile);
        if (std::string(f.path) == "index.html")
            server.Get("/", serveFile);
    }
    server.Get("/info", [this](const httplib::Request& q, httplib::Response& r) { info(q, r); });
    server.Get("/render",
               [this](const httplib::Request& q, httplib::Response& r) { renderView(q, r); });
    server.Post("/save", [this](const httplib::Request& q, httplib::Response& r) { save(q, r); });
    server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, const std::exception_ptr&) {
            sendText(res, 500, "internal error");
        });
}

Session checkOptions(const ServeOptions& o) {
    if (o.port < 0 || o.port > 65535)
        MC_THROW(InputError, "--port ", o.port, " must be from 0 to 65535");
    if (!isLoopback(o.bind) && o.token.empty()) {
        MC_THROW(InputError, "--bind ", o.bind,
                 " is reachable from other machines: give --token T (every request must "
                 "carry it), or reach a loopback viewer through an ssh tunnel");
    }
    if (!o.token.empty()) {
        for (char c : o.token) {
            if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_')
                MC_THROW(InputError, "--token: only letters, digits, '-' and '_'");
        }
    }
    Session s;
    std::error_code ec;
    s.file = fs::absolute(o.file, ec).lexically_normal().string();
    for (const io::GridSummary& g : io::listGrids(o.file)) {
        if (g.valueType == "float")
            s.grids.push_back(g.name);
    }
    if (s.grids.empty())
        MC_THROW(InputError, o.file, " holds no float grid");
    if (!o.grid.empty()) {
        auto it = std::find(s.grids.begin(), s.grids.end(), o.grid);
        if (it == s.grids.end())
            MC_THROW(InputError, o.file, " has no float grid '", o.grid, "'");
        std::rotate(s.grids.begin(), it, it + 1);  // shown first
    }
    for (const std::string& f : o.transferFiles) {
        render::loadTransferFunction(f, std::nullopt, 1.0);  // a bad file fails now
        const std::string path = fs::absolute(f, ec).lexically_normal().string();
        for (const std::string& other : s.transferFiles) {
            if (transferLabel(other) == transferLabel(path))
                MC_THROW(InputError, "two transfer files are named ", transferLabel(path));
        }
        if (render::isTransferPreset(transferLabel(path)))
            MC_THROW(InputError, "transfer file ", f, " has a preset's name");
        s.transferFiles.push_back(path);
    }
    if (!o.saveDir.empty()) {
        if (!fs::is_directory(o.saveDir, ec))
            MC_THROW(InputError, "--save-dir ", o.saveDir, " is not a folder");
        io::checkCanCreate((fs::path(o.saveDir) / "view_0001.exr").string());
    }
    s.device = o.device;
    s.deviceMemory = o.deviceMemory;
    s.tunedPaths = o.tunedPaths;
    return s;
}

}  // namespace

void serve(const ServeOptions& options) {
    // SIGINT and SIGTERM go to one thread that stops the server: blocked here, before any
    // thread (the device's, the server's) starts, so that every thread inherits the mask.
    // SIGUSR1 wakes that thread when the server stopped by itself.
    sigset_t stopSignals, previous;
    sigemptyset(&stopSignals);
    sigaddset(&stopSignals, SIGINT);
    sigaddset(&stopSignals, SIGTERM);
    sigaddset(&stopSignals, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &stopSignals, &previous);
    struct RestoreMask {
        sigset_t mask;
        ~RestoreMask() { pthread_sigmask(SIG_SETMASK, &mask, nullptr); }
    } restore{previous};

    Session session = checkOptions(options);
    ServeOptions o = options;
    if (!o.saveDir.empty())
        o.saveDir = fs::absolute(o.saveDir).lexically_normal().string();
    Viewer viewer(o, std::move(session));

    httplib::Server server;
    server.new_task_queue = [] { return new httplib::ThreadPool(kHandlerThreads); };
    // The library's default adds SO_REUSEPORT, with which a second viewer on the same port
    // would share it with the first (the kernel spreading the connections over both) instead
    // of failing. SO_REUSEADDR alone lets a restarted viewer take its port back at once.
    server.set_socket_options([](socket_t sock) {
        int yes = 1;
        setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    server.set_read_timeout(10, 0);
    server.set_write_timeout(10, 0);
    server.set_payload_max_length(64 * 1024);
    viewer.install(server);

    int port = o.port;
    if (port == 0) {
        port = server.bind_to_any_port(o.bind);
        if (port < 0)
            MC_THROW(IoError, "cannot listen on ", o.bind);
    } else if (!server.bind_to_port(o.bind, port)) {
        MC_THROW(IoError, "cannot listen on ", o.bind, " port ", port, " (in use?)");
    }
    const std::string host = o.bind.find(':') != std::string::npos ? "[" + o.bind + "]" : o.bind;
    std::cout << "vdbmarch view: http://" << host << ":" << port << "/"
              << (o.token.empty() ? "" : "?token=" + o.token)
              << "  (device: " << viewer.deviceInfo().name << "; Ctrl-C stops)" << std::endl;

    std::atomic<bool> listening{true};
    std::atomic<bool> signalled{false};
    std::thread stopper([&] {
        int sig = 0;
        // A SIGUSR1 from elsewhere while the server runs is not a request to stop.
        do {
            sigwait(&stopSignals, &sig);
        } while (sig == SIGUSR1 && listening);
        if (sig == SIGUSR1)
            return;
        signalled = true;
        viewer.queue().stop();
        // stop() closes the listening socket only once listen has started.
        while (listening && !server.is_running())
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        server.stop();
    });
    const bool ok = server.listen_after_bind();
    listening = false;
    if (!signalled)
        pthread_kill(stopper.native_handle(), SIGUSR1);  // blocked: wakes its sigwait
    stopper.join();
    if (!o.quiet)
        std::cerr << "vdbmarch view: stopped\n";
    if (!ok && !signalled)
        MC_THROW(IoError, "the server stopped listening on ", o.bind, " port ", port);
}

}  // namespace vdbmarch::viewer
