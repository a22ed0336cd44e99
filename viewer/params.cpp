#include "viewer/params.h"

#include "base/errors.h"
#include "filters/filter.h"
#include "render/modes.h"
#include "render/transfer_function.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

namespace vdbmarch::viewer {

namespace {

const std::set<std::string> kKnown = {"grid", "res",      "div",     "eye",     "lookat", "up",
                                      "fov",  "transfer", "tfrange", "density", "filter", "shading",
                                      "mode", "isovalue", "step",    "client",  "token"};

// Whole text, finite: strtod alone would take "1x" as 1 and "nan" as a number.
double parseNumber(const std::string& name, const std::string& text) {
    if (text.empty() || text.size() > 64 || std::isspace(static_cast<unsigned char>(text[0])))
        MC_THROW(InputError, "parameter '", name, "': '", text, "' is not a number");
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v))
        MC_THROW(InputError, "parameter '", name, "': '", text, "' is not a finite number");
    return v;
}

std::vector<double> parseNumbers(const std::string& name,
                                 const std::string& text,
                                 char separator,
                                 std::size_t count,
                                 const char* form) {
    std::vector<double> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t end = text.find(separator, start);
        out.push_back(parseNumber(name, text.substr(start, end - start)));
        if (end == std::string::npos)
            break;
        start = end + 1;
        if (out.size() > count)
            break;
    }
    if (out.size() != count)
        MC_THROW(InputError, "parameter '", name, "': '", text, "' is not of the form ", form);
    return out;
}

openvdb::Vec3d parseVec(const std::string& name, const std::string& text) {
    const std::vector<double> v = parseNumbers(name, text, ',', 3, "X,Y,Z");
    return {v[0], v[1], v[2]};
}

std::string shortest(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

std::string transferLabel(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

render::RenderSettings defaultSettings(const Session& session) {
    render::RenderSettings s;
    s.camera.width = 960;
    s.camera.height = 540;
    s.tunedPaths = session.tunedPaths;
    s.deviceMemory = session.deviceMemory;
    return s;
}

ViewRequest parseViewRequest(const Query& query, const Session& session) {
    std::map<std::string, std::string> q;
    for (const auto& [name, value] : query) {
        if (!kKnown.count(name))
            MC_THROW(InputError, "unknown parameter '", name, "'");
        if (!q.emplace(name, value).second)
            MC_THROW(InputError, "parameter '", name, "' is given more than once");
    }
    auto has = [&](const char* name) { return q.count(name) > 0; };

    ViewRequest r;
    render::RenderSettings& s = r.settings;
    s = defaultSettings(session);

    if (session.grids.empty())
        MC_THROW(InputError, "the file has no float grid");
    r.grid = session.grids.front();
    if (has("grid")) {
        if (std::find(session.grids.begin(), session.grids.end(), q["grid"]) == session.grids.end())
            MC_THROW(InputError, "parameter 'grid': the file has no float grid '", q["grid"], "'");
        r.grid = q["grid"];
    }

    if (has("res")) {
        const std::vector<double> v = parseNumbers("res", q["res"], 'x', 2, "WxH");
        for (double d : v) {
            if (d != std::floor(d) || d < kMinImageEdge || d > kMaxImageEdge) {
                MC_THROW(InputError,
                         "parameter 'res': width and height must be whole numbers from ",
                         kMinImageEdge, " to ", kMaxImageEdge);
            }
        }
        s.camera.width = static_cast<int>(v[0]);
        s.camera.height = static_cast<int>(v[1]);
    }
    if (has("div")) {
        const double d = parseNumber("div", q["div"]);
        if (d != std::floor(d) || d < 1 || d > kMaxPreviewDivisor)
            MC_THROW(InputError, "parameter 'div': must be a whole number from 1 to ",
                     kMaxPreviewDivisor);
        r.divisor = static_cast<int>(d);
    }

    if (has("eye") != has("lookat"))
        MC_THROW(InputError, "parameters 'eye' and 'lookat' go together");
    if (has("eye")) {
        const openvdb::Vec3d eye = parseVec("eye", q["eye"]);
        const openvdb::Vec3d at = parseVec("lookat", q["lookat"]);
        if ((eye - at).length() == 0.0)
            MC_THROW(InputError, "parameters 'eye' and 'lookat': the camera looks at itself");
        s.camera.translate = eye;
        s.camera.lookat = at;
    }
    if (has("up")) {
        s.camera.up = parseVec("up", q["up"]);
        if (s.camera.up.length() == 0.0)
            MC_THROW(InputError, "parameter 'up': must not be zero");
    }
    if (has("fov")) {
        s.camera.fovDegrees = parseNumber("fov", q["fov"]);
        if (!(s.camera.fovDegrees >= 1.0 && s.camera.fovDegrees <= 170.0))
            MC_THROW(InputError, "parameter 'fov': degrees from 1 to 170");
    }

    r.transferLabel = s.transfer;
    if (has("transfer")) {
        const std::string& t = q["transfer"];
        if (render::isTransferPreset(t)) {
            s.transfer = t;
        } else {
            // Only files named on the command line: never a path from the page.
            auto f = std::find_if(session.transferFiles.begin(), session.transferFiles.end(),
                                  [&](const std::string& p) { return transferLabel(p) == t; });
            if (f == session.transferFiles.end()) {
                std::string accepted = render::transferPresetNames();
                for (const std::string& p : session.transferFiles)
                    accepted += ", " + transferLabel(p);
                MC_THROW(InputError, "parameter 'transfer': '", t,
                         "' is not known (accepted: ", accepted, ")");
            }
            s.transfer = *f;
        }
        r.transferLabel = t;
    }
    if (has("tfrange")) {
        const std::vector<double> v = parseNumbers("tfrange", q["tfrange"], ',', 2, "LO,HI");
        if (!(v[1] > v[0]))
            MC_THROW(InputError, "parameter 'tfrange': needs LO < HI");
        s.tfRange = std::make_pair(v[0], v[1]);
    }
    if (has("density")) {
        s.densityScale = parseNumber("density", q["density"]);
        if (!(s.densityScale >= 0.0 && s.densityScale <= kMaxDensityScale))
            MC_THROW(InputError, "parameter 'density': from 0 to ", kMaxDensityScale);
    }
    if (has("filter"))
        s.filter = filters::parseFilter(q["filter"]).kind;
    if (has("shading")) {
        const std::string& v = q["shading"];
        if (v == "auto")
            s.shading = filters::Shading::Auto;
        else if (v == "phong")
            s.shading = filters::Shading::Phong;
        else if (v == "none")
            s.shading = filters::Shading::None;
        else
            MC_THROW(InputError, "parameter 'shading': '", v,
                     "' is not known (accepted: auto, phong, none)");
    }
    if (has("mode"))
        s.mode = render::parseMode(q["mode"]);
    if (has("isovalue"))
        s.isovalue = parseNumber("isovalue", q["isovalue"]);
    if (has("step")) {
        s.step = parseNumber("step", q["step"]);
        if (!(s.step >= kMinViewStep && s.step <= kMaxViewStep))
            MC_THROW(InputError, "parameter 'step': voxels from ", kMinViewStep, " to ",
                     kMaxViewStep);
    }
    if (has("client")) {
        r.client = q["client"];
        const bool ok =
            !r.client.empty() && r.client.size() <= 64 &&
            std::all_of(r.client.begin(), r.client.end(), [](char c) {
                return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
            });
        if (!ok)
            MC_THROW(InputError, "parameter 'client': 1 to 64 letters, digits, '-' or '_'");
    }
    // What render itself rejects (names the option as render does).
    render::validateSettings(s);
    return r;
}

render::RenderSettings frameSettings(const ViewRequest& request) {
    render::RenderSettings s = request.settings;
    s.camera.width = std::max(1, s.camera.width / request.divisor);
    s.camera.height = std::max(1, s.camera.height / request.divisor);
    return s;
}

std::string shellQuote(const std::string& word) {
    const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("-_./,:=+@%", c);
    });
    if (plain)
        return word;
    std::string out = "'";
    for (char c : word) {
        if (c == '\'')
            out += "'\\''";
        else
            out += c;
    }
    return out + "'";
}

std::string renderCommand(const ViewRequest& request,
                          const Session& session,
                          const render::Camera& camera,
                          const std::string& output) {
    const render::RenderSettings& s = request.settings;
    std::ostringstream c;
    c << "vdbmarch render " << shellQuote(session.file) << " --grid " << shellQuote(request.grid)
      << " -o " << shellQuote(output) << " " << camera.asOptions();
    c << " --transfer " << shellQuote(s.transfer);
    if (s.tfRange)
        c << " --tf-range " << shortest(s.tfRange->first) << "," << shortest(s.tfRange->second);
    c << " --density-scale " << shortest(s.densityScale);
    c << " --filter " << filters::filterInfo(s.filter).name;
    c << " --shading "
      << (s.shading == filters::Shading::Auto    ? "auto"
          : s.shading == filters::Shading::Phong ? "phong"
                                                 : "none");
    if (s.mode)
        c << " --mode " << render::modeName(*s.mode);
    if (s.isovalue)
        c << " --isovalue " << shortest(*s.isovalue);
    c << " --step " << shortest(s.step);
    if (!session.device.empty())
        c << " --device " << shellQuote(session.device);
    return c.str();
}

std::string nextSaveStem(const std::string& folder) {
    namespace fs = std::filesystem;
    for (int i = 1; i <= 9999; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "view_%04d", i);
        const fs::path stem = fs::path(folder) / name;
        std::error_code ec;
        if (!fs::exists(stem.string() + ".exr", ec) && !fs::exists(stem.string() + ".png", ec))
            return stem.string();
    }
    MC_THROW(IoError, "the save folder ", folder, " holds view_0001 to view_9999 already");
}

bool isLoopback(const std::string& address) {
    if (address == "localhost" || address == "::1" || address == "[::1]")
        return true;
    // 127.0.0.0/8, written as four decimal numbers.
    unsigned a, b, c, d;
    char tail;
    if (std::sscanf(address.c_str(), "%u.%u.%u.%u%c", &a, &b, &c, &d, &tail) == 4)
        return a == 127 && b < 256 && c < 256 && d < 256;
    return false;
}

bool tokensEqual(const std::string& a, const std::string& b) {
    unsigned char diff = a.size() == b.size() ? 0 : 1;
    for (std::size_t i = 0; i < a.size(); ++i)
        diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
    return diff == 0;
}

}  // namespace vdbmarch::viewer
