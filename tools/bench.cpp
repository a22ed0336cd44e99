#include "tools/bench.h"

#include "base/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vdbmarch::tools {

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double psnrOf(double mse) {
    return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

bool isValueFilter(filters::FilterKind k) {
    using K = filters::FilterKind;
    return k == K::Trilinear || k == K::CatmullRom || k == K::BSpline || k == K::Bilateral;
}

// The grid reference of one filter: the C++ reference renderer at a fine step, S x S rays per
// pixel averaged.
io::Image supersampledReference(const openvdb::FloatGrid& grid,
                                render::RenderSettings s,
                                double step,
                                int S) {
    const int w = s.camera.width, h = s.camera.height;
    s.step = step;
    s.camera.width = w * S;
    s.camera.height = h * S;
    io::Image fine = render::renderReferenceFrame(grid, s);  // not const: returned by move
    if (S == 1)
        return fine;
    io::Image out;
    out.width = w;
    out.height = h;
    out.rgba.assign(static_cast<std::size_t>(w) * h * 4, 0.0f);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double acc[4] = {0, 0, 0, 0};
            for (int j = 0; j < S; ++j)
                for (int i = 0; i < S; ++i)
                    for (int c = 0; c < 4; ++c)
                        acc[c] += fine.pixel(x * S + i, y * S + j)[c];
            for (int c = 0; c < 4; ++c)
                out.pixel(x, y)[c] = static_cast<float>(acc[c] / (S * S));
        }
    }
    return out;
}

std::string num(double v, const char* fmt = "%.4g") {
    char b[40];
    std::snprintf(b, sizeof b, fmt, v);
    return b;
}

// Black, red, yellow, white: e in [0, 1].
void heat(double e, float* rgb) {
    e = std::clamp(e, 0.0, 1.0) * 3.0;
    rgb[0] = static_cast<float>(std::min(e, 1.0));
    rgb[1] = static_cast<float>(std::clamp(e - 1.0, 0.0, 1.0));
    rgb[2] = static_cast<float>(std::clamp(e - 2.0, 0.0, 1.0));
}

std::string plural(long long n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

BenchEstimate estimateBench(const BenchOptions& o) {
    BenchEstimate e;
    e.configurations = static_cast<int>(o.filters.size() * o.steps.size() * o.paths.size());
    e.repeats = o.repeats;
    e.deviceRenders = static_cast<long long>(e.configurations) * (o.repeats + 1);
    e.analytic = o.analytic.has_value();
    e.referenceRenders = e.analytic ? 2 : static_cast<int>(o.filters.size());
    e.supersample = o.supersample;
    return e;
}

std::string describeEstimate(const BenchEstimate& e) {
    std::string out =
        plural(e.configurations, "configuration", "configurations") +
        " (filters x steps x paths) x (" + plural(e.repeats, "repeat", "repeats") +
        " + 1 untimed) = " + plural(e.deviceRenders, "device render", "device renders") +
        ", plus " + std::to_string(e.referenceRenders);
    if (e.analytic)
        return out + " analytic reference renders on the host";
    return out + " reference " + (e.referenceRenders == 1 ? "render" : "renders") +
           " on the host (the C++ reference renderer, one a filter, " +
           std::to_string(e.supersample) + "x" + std::to_string(e.supersample) + " rays a pixel)";
}

ImageError compareImages(const io::Image& image, const io::Image& reference) {
    if (image.width != reference.width || image.height != reference.height ||
        image.rgba.size() != reference.rgba.size()) {
        MC_THROW(InputError, "image ", image.width, "x", image.height, " and reference ",
                 reference.width, "x", reference.height, " differ in size");
    }
    ImageError e;
    double sum = 0.0, sumAlpha = 0.0;
    const std::size_t pixels = image.rgba.size() / 4;
    for (std::size_t p = 0; p < pixels; ++p) {
        for (int c = 0; c < 4; ++c) {
            const double d = static_cast<double>(image.rgba[4 * p + c]) - reference.rgba[4 * p + c];
            if (c < 3) {
                sum += d * d;
                e.maxAbs = std::max(e.maxAbs, std::abs(d));
            } else {
                sumAlpha += d * d;
                e.alphaMaxAbs = std::max(e.alphaMaxAbs, std::abs(d));
            }
        }
    }
    const double mse = pixels ? sum / (3.0 * pixels) : 0.0;
    const double mseAlpha = pixels ? sumAlpha / pixels : 0.0;
    e.rmse = std::sqrt(mse);
    e.psnr = psnrOf(mse);
    e.alphaRmse = std::sqrt(mseAlpha);
    e.alphaPsnr = psnrOf(mseAlpha);
    return e;
}

BenchReport runBench(const openvdb::FloatGrid& grid,
                     const BenchOptions& o,
                     device::Context& context,
                     device::ProgramCache& programs) {
    if (o.filters.empty() || o.paths.empty() || o.steps.empty())
        MC_THROW(InputError, "--filters, --paths and --steps need at least one value each");
    if (o.repeats < 1)
        MC_THROW(InputError, "--repeats ", o.repeats, " must be at least 1");
    if (o.supersample < 1 || o.supersample > 16)
        MC_THROW(InputError, "--supersample ", o.supersample, " must lie in 1..16");
    for (filters::FilterKind k : o.filters) {
        if (!isValueFilter(k)) {
            MC_THROW(InputError,
                     "bench compares value filters (trilinear, catmull-rom, bspline, "
                     "bilateral); '",
                     filters::filterInfo(k).name, "' is not one");
        }
    }
    for (double step : o.steps) {
        if (!(step > 0.0) || !std::isfinite(step))
            MC_THROW(InputError, "--steps: ", step, " is not a positive number of voxels");
    }
    render::RenderSettings base = o.base;
    base.shading = filters::Shading::None;
    base.ao = false;
    render::validateSettings(base);
    auto say = [&](const std::string& s) {
        if (o.progress)
            o.progress(s);
    };

    BenchReport report;
    report.scene = o.scene;
    report.device = context.info().name;

    if (o.analytic) {
        say("analytic reference");
        const render::FramePlan plan = render::planFrame(grid, base);
        const double h = o.referenceStep > 0.0 ? o.referenceStep : kAnalyticStep;
        const io::Image coarse = renderAnalytic(plan, grid.transform(), *o.analytic, h);
        const io::Image fine = renderAnalytic(plan, grid.transform(), *o.analytic, h / 2.0);
        const ImageError change = compareImages(coarse, fine);
        report.referenceChange = std::max(change.maxAbs, change.alphaMaxAbs);
        report.referenceStep = h / 2.0;
        report.reference = "analytic field, midpoint quadrature";
        for (filters::FilterKind k : o.filters)
            report.references.emplace_back(k, fine);
    } else {
        const double step = o.referenceStep > 0.0
                                ? o.referenceStep
                                : *std::min_element(o.steps.begin(), o.steps.end()) / 4.0;
        report.referenceStep = step;
        report.reference = "C++ reference renderer, same filter, " + std::to_string(o.supersample) +
                           "x" + std::to_string(o.supersample) + " rays per pixel";
        for (filters::FilterKind k : o.filters) {
            say(std::string("reference for ") + filters::filterInfo(k).name);
            render::RenderSettings s = base;
            s.filter = k;
            report.references.emplace_back(k, supersampledReference(grid, s, step, o.supersample));
        }
    }

    for (std::size_t f = 0; f < o.filters.size(); ++f) {
        const filters::FilterKind k = o.filters[f];
        const io::Image& ref = report.references[f].second;
        for (double step : o.steps) {
            for (std::size_t p = 0; p < o.paths.size(); ++p) {
                render::RenderSettings s = base;
                s.filter = k;
                s.step = step;
                s.path = o.paths[p];
                say(std::string(filters::filterInfo(k).name) + " step " + num(step) + " " +
                    device::pathName(o.paths[p]));
                BenchRun run{k, step, o.paths[p], {}, {}, 0.0};
                render::RenderStats stats;
                // The first render is untimed: it builds the program on first use.
                io::Image image = render::renderFrame(grid, s, context, programs, stats);
                for (int r = 0; r < o.repeats; ++r) {
                    image = render::renderFrame(grid, s, context, programs, stats);
                    run.times.push_back(stats.renderSeconds - stats.buildSeconds);
                }
                run.median = median(run.times);
                run.error = compareImages(image, ref);
                report.runs.push_back(run);
                if (p == 0)
                    report.images.push_back(BenchImage{k, step, std::move(image)});
            }
        }
    }
    return report;
}

std::string benchTable(const BenchReport& r) {
    std::ostringstream out;
    out << "scene " << r.scene << ", device " << r.device << "\nreference: " << r.reference
        << ", step " << r.referenceStep << " voxels";
    if (r.referenceChange >= 0.0)
        out << " (halving the step changes it by at most " << num(r.referenceChange, "%.2e") << ")";
    out << "\n";
    // Paths in the order benched.
    std::vector<std::string> paths;
    for (const BenchRun& run : r.runs) {
        const std::string p = device::pathName(run.path);
        if (std::find(paths.begin(), paths.end(), p) == paths.end())
            paths.push_back(p);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%-12s %6s %10s %10s %8s %10s %8s", "filter", "step", "rmse",
                  "max abs", "psnr dB", "alpha rmse", "a psnr");
    out << line;
    for (const std::string& p : paths)
        out << " " << std::string(std::max<int>(0, 10 - static_cast<int>(p.size()) - 2), ' ') << p
            << " s";
    out << "\n";
    for (std::size_t i = 0; i < r.runs.size();) {
        const BenchRun& a = r.runs[i];
        std::snprintf(line, sizeof line, "%-12s %6g %10.3e %10.3e %8.2f %10.3e %8.2f",
                      filters::filterInfo(a.filter).name, a.step, a.error.rmse, a.error.maxAbs,
                      a.error.psnr, a.error.alphaRmse, a.error.alphaPsnr);
        out << line;
        std::size_t j = i;
        for (; j < r.runs.size() && r.runs[j].filter == a.filter && r.runs[j].step == a.step; ++j) {
            std::snprintf(line, sizeof line, " %10.4f", r.runs[j].median);
            out << line;
        }
        out << "\n";
        i = j;
    }
    return out.str();
}

std::string benchCsv(const BenchReport& r) {
    std::ostringstream out;
    out << "scene,filter,step,path,rmse,max_abs,psnr_db,alpha_rmse,alpha_max_abs,alpha_psnr_db,"
           "median_s,min_s,max_s\n";
    for (const BenchRun& run : r.runs) {
        const auto [mn, mx] = std::minmax_element(run.times.begin(), run.times.end());
        out << r.scene << "," << filters::filterInfo(run.filter).name << "," << run.step << ","
            << device::pathName(run.path) << "," << run.error.rmse << "," << run.error.maxAbs << ","
            << run.error.psnr << "," << run.error.alphaRmse << "," << run.error.alphaMaxAbs << ","
            << run.error.alphaPsnr << "," << run.median << "," << *mn << "," << *mx << "\n";
    }
    return out.str();
}

std::string benchJson(const BenchReport& r) {
    auto finite = [](double v) -> nlohmann::ordered_json {
        if (std::isfinite(v))
            return v;
        return nullptr;  // JSON has no infinity: identical images have no PSNR
    };
    nlohmann::ordered_json j;
    j["scene"] = r.scene;
    j["device"] = r.device;
    j["reference"] = r.reference;
    j["reference_step"] = r.referenceStep;
    if (r.referenceChange >= 0.0)
        j["reference_change_on_halving"] = r.referenceChange;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const BenchRun& run : r.runs) {
        nlohmann::ordered_json e;
        e["filter"] = filters::filterInfo(run.filter).name;
        e["step"] = run.step;
        e["path"] = device::pathName(run.path);
        e["rmse"] = run.error.rmse;
        e["max_abs"] = run.error.maxAbs;
        e["psnr_db"] = finite(run.error.psnr);
        e["alpha_rmse"] = run.error.alphaRmse;
        e["alpha_max_abs"] = run.error.alphaMaxAbs;
        e["alpha_psnr_db"] = finite(run.error.alphaPsnr);
        e["times_s"] = run.times;
        e["median_s"] = run.median;
        runs.push_back(e);
    }
    j["runs"] = runs;
    return j.dump(2) + "\n";
}

io::Image benchFigure(const BenchReport& r, double step, double gain) {
    std::vector<const BenchImage*> shown;
    for (const BenchImage& b : r.images) {
        if (b.step == step)
            shown.push_back(&b);
    }
    if (shown.empty() || r.references.empty())
        MC_THROW(InputError, "the figure's step ", step, " was not benched");
    const int w = shown.front()->image.width, h = shown.front()->image.height;
    const int gap = 4, cols = static_cast<int>(shown.size()) + 1;
    io::Image fig;
    fig.width = cols * w + (cols - 1) * gap;
    fig.height = 2 * h + gap;
    fig.rgba.assign(static_cast<std::size_t>(fig.width) * fig.height * 4, 0.0f);
    for (std::size_t i = 3; i < fig.rgba.size(); i += 4)
        fig.rgba[i] = 1.0f;
    // Colour is premultiplied: as stored it is the render over black, shown opaque.
    auto blit = [&](const io::Image& src, int col) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    fig.pixel(col * (w + gap) + x, y)[c] = src.pixel(x, y)[c];
    };
    const io::Image& firstRef = r.references.front().second;
    blit(firstRef, 0);
    for (std::size_t i = 0; i < shown.size(); ++i) {
        blit(shown[i]->image, static_cast<int>(i) + 1);
        const io::Image* ref = &firstRef;
        for (const auto& [kind, image] : r.references) {
            if (kind == shown[i]->filter)
                ref = &image;
        }
        const int x0 = (static_cast<int>(i) + 1) * (w + gap), y0 = h + gap;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                double e = 0.0;
                for (int c = 0; c < 3; ++c) {
                    e = std::max(e, std::abs(static_cast<double>(shown[i]->image.pixel(x, y)[c]) -
                                             ref->pixel(x, y)[c]));
                }
                heat(e * gain, fig.pixel(x0 + x, y0 + y));
            }
        }
    }
    return fig;
}

}  // namespace vdbmarch::tools
