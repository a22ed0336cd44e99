#include "tools/tune.h"

#include "base/errors.h"
#include "render/camera.h"
#include "render/frame.h"
#include "tools/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vdbmarch::tools {

const char* configPathName(const TuneConfig& config) {
    return config.path ? device::pathName(*config.path) : "auto";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

openvdb::Vec3d rotateAboutY(const openvdb::Vec3d& v, double radians) {
    const double c = std::cos(radians), s = std::sin(radians);
    return openvdb::Vec3d(c * v.x() + s * v.z(), v.y(), -s * v.x() + c * v.z());
}

const char* outcomeName(TuneOutcome o) {
    switch (o) {
        case TuneOutcome::Measured:
            return "measured";
        case TuneOutcome::StoppedEarly:
            return "stopped-early";
        case TuneOutcome::Skipped:
            return "skipped";
    }
    return "?";
}

// A table column of a statistic: at least as wide as its header.
int columnWidth(render::Stat id) {
    return std::max(8, static_cast<int>(std::strlen(render::statInfo(id).header)));
}

std::string statCell(const render::RenderStats& counts, render::Stat id) {
    return render::formatStat(counts, render::OuterTimes{}, id, true);
}

// The shortest text that reads back as the same double (config files must round-trip).
std::string stepText(double step) {
    char b[40];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(b, sizeof b, "%.*g", digits, step);
        if (std::strtod(b, nullptr) == step)
            break;
    }
    return b;
}

// Every configuration of the sweep, in the order it runs.
std::vector<TuneConfig> sweepConfigs(const TuneOptions& o) {
    const std::vector<double> steps = o.steps.empty() ? std::vector<double>{o.base.step} : o.steps;
    // No paths to sweep: the base's path, which when empty leaves the choice to the renderer's
    // auto, as a default render does.
    std::vector<std::optional<device::Path>> paths(o.paths.begin(), o.paths.end());
    if (paths.empty())
        paths.push_back(o.base.path);
    std::vector<TuneConfig> configs;
    for (const std::optional<device::Path>& p : paths)
        for (double step : steps)
            for (int tile : o.tiles)
                for (int brick : o.bricks)
                    configs.push_back(TuneConfig{brick, tile, step, p});
    return configs;
}

}  // namespace

TuneEstimate estimateTune(const TuneOptions& o) {
    TuneEstimate e;
    e.configurations = static_cast<int>(sweepConfigs(o).size());
    e.repeats = o.repeats;
    e.views = o.views;
    e.frames = static_cast<long long>(e.configurations) * e.repeats + 1;
    e.renders = e.frames * e.views;
    return e;
}

std::string describeEstimate(const TuneEstimate& e) {
    const long long timed = e.renders - e.views;
    std::string out = plural(e.configurations, "configuration", "configurations") + " x " +
                      plural(e.repeats, "repeat", "repeats");
    if (e.views > 1)
        out += " x " + plural(e.views, "view", "views");
    out += " = " + plural(timed, "render", "renders") + ", plus " +
           (e.views > 1 ? "a warm-up frame of " + std::to_string(e.views) : "1 warm-up") + ": " +
           std::to_string(e.renders) + " in all";
    return out;
}

std::vector<render::CameraSettings> orbitCameras(const openvdb::FloatGrid& grid,
                                                 const render::CameraSettings& base,
                                                 int views) {
    if (views < 1)
        MC_THROW(InputError, "--views ", views, " must be at least 1");
    if (views == 1)
        return {base};
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (active.empty())
        MC_THROW(InputError, "the grid has no active voxels to orbit around");
    const openvdb::BBoxd bounds = render::worldBounds(grid.transform(), active);
    const render::Camera cam = render::resolveCamera(base, bounds);
    const openvdb::Vec3d centre = bounds.getCenter();
    // The point the camera looks at, at the depth of the volume's centre.
    const double depth = (centre - cam.eye).dot(-cam.back);
    const openvdb::Vec3d target = cam.eye - cam.back * (depth > 0.0 ? depth : 1.0);
    std::vector<render::CameraSettings> out;
    for (int i = 0; i < views; ++i) {
        const double a = 2.0 * kPi * i / views;
        render::CameraSettings c = base;
        c.translate = centre + rotateAboutY(cam.eye - centre, a);
        c.rotate.reset();
        c.lookat = centre + rotateAboutY(target - centre, a);
        c.up = rotateAboutY(cam.upAxis, a);
        out.push_back(c);
    }
    return out;
}

TuneReport runTune(const openvdb::FloatGrid& grid,
                   const TuneOptions& o,
                   device::Context& context,
                   device::ProgramCache& programs) {
    if (o.bricks.empty() || o.tiles.empty())
        MC_THROW(InputError, "--bricks and --tiles need at least one value each");
    if (o.repeats < 1)
        MC_THROW(InputError, "--repeats ", o.repeats, " must be at least 1");
    if (!(o.earlyStopFactor == 0.0 || o.earlyStopFactor >= 1.0))
        MC_THROW(InputError, "--early-stop ", o.earlyStopFactor, " must be 0 (off) or >= 1");
    const std::vector<render::CameraSettings> cameras = orbitCameras(grid, o.base.camera, o.views);
    const std::vector<TuneConfig> configs = sweepConfigs(o);

    TuneReport report;
    report.device = context.info().name;
    report.views = o.views;
    report.repeats = o.repeats;
    report.earlyStopFactor = o.earlyStopFactor;

    // One frame per view; returns its wall time without program builds.
    auto renderOnce = [&](const TuneConfig& c, render::RenderStats* counts) {
        render::RenderSettings s = o.base;
        s.brickSize = c.brickSize;
        s.tile = c.tile;
        s.step = c.step;
        s.path = c.path;
        double seconds = 0.0;
        for (const render::CameraSettings& cam : cameras) {
            s.camera = cam;
            render::RenderStats stats;
            render::renderFrame(grid, s, context, programs, stats);
            seconds += stats.renderSeconds - stats.buildSeconds;
            if (counts)
                render::mergeStats(*counts, stats);
        }
        return seconds;
    };

    // Warm-up, untimed, with the first configuration the renderer accepts: builds the program
    // and touches the allocator, so the first measured configuration is not charged for it.
    // Errors are reported when their configuration runs.
    for (const TuneConfig& c : configs) {
        try {
            renderOnce(c, nullptr);
            break;
        } catch (const InputError&) {
        } catch (const DeviceError&) {
        }
    }

    double bestMedian = 0.0;
    bool haveBest = false;
    int done = 0;
    for (const TuneConfig& c : configs) {
        TuneResult r;
        r.config = c;
        try {
            for (int rep = 0; rep < o.repeats; ++rep) {
                render::RenderStats counts;
                r.times.push_back(renderOnce(c, &counts));
                r.counts = counts;
                if (rep == 0 && haveBest && o.earlyStopFactor > 0.0 && o.repeats > 1 &&
                    r.times[0] > o.earlyStopFactor * bestMedian) {
                    r.outcome = TuneOutcome::StoppedEarly;
                    break;
                }
            }
        } catch (const InputError& e) {
            r.outcome = TuneOutcome::Skipped;
            r.reason = e.what();
        } catch (const DeviceError& e) {
            r.outcome = TuneOutcome::Skipped;
            r.reason = e.what();
        }
        if (r.outcome == TuneOutcome::Skipped) {
            r.times.clear();
            r.counts = render::RenderStats{};
        } else {
            r.median = median(r.times);
            r.minimum = *std::min_element(r.times.begin(), r.times.end());
            r.maximum = *std::max_element(r.times.begin(), r.times.end());
        }
        if (r.outcome == TuneOutcome::Measured && (!haveBest || r.median < bestMedian)) {
            bestMedian = r.median;
            haveBest = true;
        }
        report.results.push_back(r);
        ++done;
        if (o.progress)
            o.progress(
                TuneProgress{done, static_cast<int>(configs.size()), &report.results.back()});
    }

    auto rank = [](const TuneResult& r) {
        return r.outcome == TuneOutcome::Measured       ? 0
               : r.outcome == TuneOutcome::StoppedEarly ? 1
                                                        : 2;
    };
    std::stable_sort(report.results.begin(), report.results.end(),
                     [&](const TuneResult& a, const TuneResult& b) {
                         if (rank(a) != rank(b))
                             return rank(a) < rank(b);
                         return rank(a) < 2 && a.median < b.median;
                     });
    if (!report.results.empty() && report.results.front().outcome == TuneOutcome::Measured)
        report.best = 0;
    return report;
}

std::string tuneTable(const TuneReport& report) {
    std::ostringstream out;
    char line[512];
    out << "device " << report.device << ", " << report.views << " view(s) per frame, "
        << report.repeats << " repeat(s)";
    if (report.earlyStopFactor > 0.0)
        out << ", early stop above " << report.earlyStopFactor << "x the best median";
    out << "\n";
    std::snprintf(line, sizeof line, "%-5s %-8s %5s %4s %5s %10s %10s %10s", "rank", "path",
                  "brick", "tile", "step", "median s", "min s", "max s");
    out << line;
    for (render::Stat id : kTuneTableStats) {
        std::snprintf(line, sizeof line, " %*s", columnWidth(id), render::statInfo(id).header);
        out << line;
    }
    std::snprintf(line, sizeof line, "  %s\n", "note");
    out << line;
    int rankNo = 0;
    for (const TuneResult& r : report.results) {
        ++rankNo;
        const TuneConfig& c = r.config;
        if (r.outcome == TuneOutcome::Skipped) {
            std::snprintf(line, sizeof line, "%-5s %-8s %5d %4d %5s  skipped: %s\n", "-",
                          configPathName(c), c.brickSize, c.tile, stepText(c.step).c_str(),
                          r.reason.c_str());
            out << line;
            continue;
        }
        std::snprintf(line, sizeof line, "%-5d %-8s %5d %4d %5s %10.4f %10.4f %10.4f", rankNo,
                      configPathName(c), c.brickSize, c.tile, stepText(c.step).c_str(), r.median,
                      r.minimum, r.maximum);
        out << line;
        for (render::Stat id : kTuneTableStats) {
            std::snprintf(line, sizeof line, " %*s", columnWidth(id),
                          statCell(r.counts, id).c_str());
            out << line;
        }
        std::snprintf(line, sizeof line, "  %s\n",
                      r.outcome == TuneOutcome::StoppedEarly ? "stopped early (1 run)" : "");
        out << line;
    }
    if (report.best) {
        const TuneResult& b = report.results[*report.best];
        std::snprintf(line, sizeof line,
                      "recommended: --brick %d --tile %d --step %s --path %s (median %.4f s)\n",
                      b.config.brickSize, b.config.tile, stepText(b.config.step).c_str(),
                      configPathName(b.config), b.median);
        out << line;
    } else {
        out << "no configuration could be measured: nothing to recommend\n";
    }
    return out.str();
}

std::string tuneCsv(const TuneReport& report) {
    std::ostringstream out;
    out << "rank,path,brick,tile,step,outcome,median_s,min_s,max_s,runs";
    for (render::Stat id : kTuneCountStats)
        out << "," << render::statInfo(id).key;
    out << ",reason\n";
    int rankNo = 0;
    for (const TuneResult& r : report.results) {
        ++rankNo;
        std::string reason = r.reason;
        std::replace(reason.begin(), reason.end(), '"', '\'');
        out << rankNo << "," << configPathName(r.config) << "," << r.config.brickSize << ","
            << r.config.tile << "," << stepText(r.config.step) << "," << outcomeName(r.outcome)
            << "," << r.median << "," << r.minimum << "," << r.maximum << "," << r.times.size();
        for (render::Stat id : kTuneCountStats)
            render::visitStat(r.counts, render::OuterTimes{}, id,
                              [&](const auto& value) { out << "," << value; });
        out << ",\"" << reason << "\"\n";
    }
    return out.str();
}

std::string tuneJson(const TuneReport& report) {
    nlohmann::ordered_json j;
    j["device"] = report.device;
    j["views"] = report.views;
    j["repeats"] = report.repeats;
    j["early_stop_factor"] = report.earlyStopFactor;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const TuneResult& r : report.results) {
        nlohmann::ordered_json e;
        e["path"] = configPathName(r.config);
        e["brick"] = r.config.brickSize;
        e["tile"] = r.config.tile;
        e["step"] = r.config.step;
        e["outcome"] = outcomeName(r.outcome);
        if (r.outcome == TuneOutcome::Skipped) {
            e["reason"] = r.reason;
        } else {
            e["times_s"] = r.times;
            e["median_s"] = r.median;
            e["min_s"] = r.minimum;
            e["max_s"] = r.maximum;
            for (render::Stat id : kTuneCountStats)
                render::visitStat(r.counts, render::OuterTimes{}, id,
                                  [&](const auto& value) { e[render::statInfo(id).key] = value; });
        }
        list.push_back(e);
    }
    j["results"] = list;
    if (report.best) {
        const TuneResult& b = report.results[*report.best];
        j["recommended"] = {{"brick", b.config.brickSize},
                            {"tile", b.config.tile},
                            {"step", b.config.step},
                            {"path", configPathName(b.config)},
                            {"median_s", b.median}};
    } else {
        j["recommended"] = nullptr;
    }
    return j.dump(2) + "\n";
}

std::string recommendationConfig(const TuneReport& report) {
    if (!report.best)
        MC_THROW(InputError, "no configuration could be measured: nothing to recommend");
    const TuneResult& b = report.results[*report.best];
    std::ostringstream out;
    char line[160];
    std::snprintf(line, sizeof line, "# vdbmarch tune recommendation: median %.4f s on %s\n",
                  b.median, report.device.c_str());
    out << line
        << "# Read by 'vdbmarch render --config FILE'; options given on the command line win.\n"
        << "brick = " << b.config.brickSize << "\n"
        << "tile = " << b.config.tile << "\n"
        << "step = " << stepText(b.config.step) << "\n"
        << "path = " << configPathName(b.config) << "\n";
    return out.str();
}

}  // namespace vdbmarch::tools
