#include "tools/bench.h"

#include "base/errors.h"
#include "tools/figure_text.h"
#include "tools/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vdbmarch::tools {

namespace {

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

std::vector<std::size_t> paretoFront(const std::vector<BenchRun>& runs) {
    std::vector<std::size_t> front;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        bool beaten = false;
        for (std::size_t j = 0; j < runs.size() && !beaten; ++j) {
            const BenchRun &a = runs[j], &b = runs[i];
            beaten = a.median <= b.median && a.error.rmse <= b.error.rmse &&
                     (a.median < b.median || a.error.rmse < b.error.rmse);
        }
        if (!beaten)
            front.push_back(i);
    }
    std::sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
        return runs[a].median < runs[b].median ||
               (runs[a].median == runs[b].median && runs[a].error.rmse < runs[b].error.rmse);
    });
    return front;
}

const float* benchFilterColour(filters::FilterKind kind) {
    static const float trilinear[3] = {0.35f, 0.65f, 1.0f}, catmullRom[3] = {1.0f, 0.6f, 0.2f},
                       bspline[3] = {0.45f, 0.9f, 0.45f}, other[3] = {0.9f, 0.45f, 0.9f};
    switch (kind) {
        case filters::FilterKind::Trilinear:
            return trilinear;
        case filters::FilterKind::CatmullRom:
            return catmullRom;
        case filters::FilterKind::BSpline:
            return bspline;
        default:
            return other;
    }
}

namespace {

// The fastest path's run of a filter at a step; null when there is none.
const BenchRun* fastestRun(const BenchReport& r, filters::FilterKind filter, double step) {
    const BenchRun* best = nullptr;
    for (const BenchRun& run : r.runs) {
        if (run.filter == filter && run.step == step && (!best || run.median < best->median))
            best = &run;
    }
    return best;
}

// Error against time, both on log scales: every run a square in its filter's colour, the
// Pareto front joined by a white line, the axes' ranges written at their ends.
void drawParetoPlot(io::Image& fig, const BenchReport& r, int x0, int y0, int w, int h, int scale) {
    static const float white[3] = {1, 1, 1}, grey[3] = {0.5f, 0.5f, 0.5f};
    const int line = (kGlyphHeight + 3) * scale;
    drawText(fig, x0, y0, "RMSE AGAINST TIME, LOG SCALES", scale, white, w);
    // The plot's box, inside margins for the labels.
    const int bx0 = x0 + 2 * scale, bx1 = x0 + w - 2 * scale;
    const int by0 = y0 + 2 * line, by1 = y0 + h - 2 * line;
    if (bx1 - bx0 < 8 || by1 - by0 < 8)
        return;
    drawLine(fig, bx0, by1, bx1, by1, grey);
    drawLine(fig, bx0, by0, bx0, by1, grey);
    double t0 = std::numeric_limits<double>::infinity(), t1 = 0.0, e0 = t0, e1 = 0.0;
    for (const BenchRun& run : r.runs) {
        if (run.median > 0.0 && run.error.rmse > 0.0) {
            t0 = std::min(t0, run.median);
            t1 = std::max(t1, run.median);
            e0 = std::min(e0, run.error.rmse);
            e1 = std::max(e1, run.error.rmse);
        }
    }
    if (!(t1 > 0.0))
        return;  // no run with a time and an error to place
    // A range of one value is widened so that its point sits in the middle.
    if (t1 <= t0) {
        t0 /= 2;
        t1 *= 2;
    }
    if (e1 <= e0) {
        e0 /= 2;
        e1 *= 2;
    }
    const int m = 3 * scale;  // markers stay inside the box
    auto px = [&](double t) {
        return bx0 + m +
               static_cast<int>(std::lround((std::log(t) - std::log(t0)) /
                                            (std::log(t1) - std::log(t0)) * (bx1 - bx0 - 2 * m)));
    };
    auto py = [&](double e) {
        return by1 - m -
               static_cast<int>(std::lround((std::log(e) - std::log(e0)) /
                                            (std::log(e1) - std::log(e0)) * (by1 - by0 - 2 * m)));
    };
    const std::vector<std::size_t> front = paretoFront(r.runs);
    std::vector<std::size_t> placed;
    for (std::size_t i : front) {
        if (r.runs[i].median > 0.0 && r.runs[i].error.rmse > 0.0)
            placed.push_back(i);
    }
    for (std::size_t k = 1; k < placed.size(); ++k) {
        const BenchRun &a = r.runs[placed[k - 1]], &b = r.runs[placed[k]];
        drawLine(fig, px(a.median), py(a.error.rmse), px(b.median), py(b.error.rmse), white);
    }
    const int half = std::max(1, scale);
    for (const BenchRun& run : r.runs) {
        if (!(run.median > 0.0 && run.error.rmse > 0.0))
            continue;
        const int x = px(run.median), y = py(run.error.rmse);
        fillRect(fig, x - half, y - half, x + half + 1, y + half + 1,
                 benchFilterColour(run.filter));
    }
    drawText(fig, bx0, by0 - line, "RMSE " + num(e1, "%.2e"), scale, grey, w);
    drawText(fig, bx0, by1 + scale * 2, num(t0, "%.3g") + " S", scale, grey, w / 2);
    const std::string tMax = num(t1, "%.3g") + " S";
    drawText(fig, bx1 - textWidth(tMax, scale), by1 + scale * 2, tMax, scale, grey);
    drawText(fig, bx0, by1 + scale * 2 + line, "BOTTOM: RMSE " + num(e0, "%.2e"), scale, grey, w);
}

}  // namespace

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
    // Labels in a strip under the panels: four lines of text scaled with the panels.
    const int scale = std::max(1, w / 96);
    const int line = (kGlyphHeight + 3) * scale, strip = 4 * line + gap;
    const int plotW = 2 * h + gap;
    io::Image fig;
    fig.width = cols * w + (cols - 1) * gap + gap + plotW;
    fig.height = 2 * h + gap + strip;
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
    static const float white[3] = {1, 1, 1};
    const int labelY = 2 * h + 2 * gap;
    const io::Image& firstRef = r.references.front().second;
    blit(firstRef, 0);
    drawText(fig, 0, labelY, "REFERENCE", scale, white, w);
    drawText(fig, 0, labelY + line, r.referenceChange >= 0.0 ? "ANALYTIC" : "C++ RENDERER", scale,
             white, w);
    drawText(fig, 0, labelY + 2 * line, "STEP " + num(r.referenceStep, "%.3g"), scale, white, w);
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
        const float* colour = benchFilterColour(shown[i]->filter);
        drawText(fig, x0, labelY, filters::filterInfo(shown[i]->filter).name, scale, colour, w);
        drawText(fig, x0, labelY + line, "STEP " + num(step, "%.3g"), scale, white, w);
        if (const BenchRun* run = fastestRun(r, shown[i]->filter, step)) {
            drawText(fig, x0, labelY + 2 * line, "RMSE " + num(run->error.rmse, "%.2e"), scale,
                     white, w);
            drawText(fig, x0, labelY + 3 * line,
                     num(run->median, "%.3g") + " S " + device::pathName(run->path), scale, white,
                     w);
        }
    }
    drawParetoPlot(fig, r, cols * (w + gap), 0, plotW, 2 * h + gap, scale);
    // The plot's legend, under it: each filter's name in its colour.
    std::vector<filters::FilterKind> legend;
    for (const BenchRun& run : r.runs) {
        if (std::find(legend.begin(), legend.end(), run.filter) == legend.end())
            legend.push_back(run.filter);
    }
    for (std::size_t i = 0; i < legend.size() && i < 4; ++i) {
        drawText(fig, cols * (w + gap), labelY + static_cast<int>(i) * line,
                 filters::filterInfo(legend[i]).name, scale, benchFilterColour(legend[i]), plotW);
    }
    return fig;
}

}  // namespace vdbmarch::tools
