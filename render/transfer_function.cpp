#include "render/transfer_function.h"

#include "base/errors.h"
#include "filters/filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

namespace vdbmarch::render {

namespace {
constexpr int kTableSize = 1024;

struct ControlPoint {
    double u;  // position in [0, 1]
    double r, g, b, sigma;
};

// Samples piecewise-linear control points at kTableSize evenly spaced positions. Extinction
// is capped at kSigmaOpaque so that the table holds finite floats only: the lookup interpolates
// a + w (b - a), which an infinite entry would turn into NaN.
std::vector<float> tabulate(std::vector<ControlPoint> pts) {
    for (ControlPoint& p : pts)
        p.sigma = std::min(p.sigma, kSigmaOpaque);
    std::vector<float> table(4 * kTableSize);
    std::size_t seg = 0;
    for (int i = 0; i < kTableSize; ++i) {
        const double u = static_cast<double>(i) / (kTableSize - 1);
        while (seg + 2 < pts.size() && u > pts[seg + 1].u)
            ++seg;
        const ControlPoint& a = pts[seg];
        const ControlPoint& b = pts[std::min(seg + 1, pts.size() - 1)];
        const double w = b.u > a.u ? std::clamp((u - a.u) / (b.u - a.u), 0.0, 1.0) : 0.0;
        table[4 * i + 0] = static_cast<float>(a.r + w * (b.r - a.r));
        table[4 * i + 1] = static_cast<float>(a.g + w * (b.g - a.g));
        table[4 * i + 2] = static_cast<float>(a.b + w * (b.b - a.b));
        table[4 * i + 3] = static_cast<float>(a.sigma + w * (b.sigma - a.sigma));
    }
    return table;
}
// Control points of the presets over u in [0, 1]; empty for an unknown name.
std::vector<ControlPoint> presetPoints(const std::string& name,
                                       double lo,
                                       double hi,
                                       double scale) {
    // Linear in u so that sigma = scale * v exactly where the range starts at zero.
    const double s0 = scale * lo, s1 = scale * hi;
    if (name == "density")
        return {{0.0, 1, 1, 1, s0}, {1.0, 1, 1, 1, s1}};
    if (name == "heat") {
        return {{0.0, 0, 0, 0, s0},
                {1.0 / 3, 1, 0.1, 0.02, s0 + (s1 - s0) / 3},
                {2.0 / 3, 1, 0.8, 0.1, s0 + 2 * (s1 - s0) / 3},
                {1.0, 1, 1, 0.9, s1}};
    }
    if (name == "ct") {
        // Positions as fractions of the range; for density = (HU + 1024) / 4057 over [0, 1]:
        // skin about 0.22-0.30, bone 0.40-0.75.
        const double k = scale * 10.0;
        return {{0.0, 0, 0, 0, 0},
                {0.20, 0.9, 0.55, 0.4, 0},
                {0.24, 0.9, 0.6, 0.45, 0.02 * k},
                {0.30, 0.9, 0.6, 0.45, 0.02 * k},
                {0.34, 0.9, 0.7, 0.6, 0},
                {0.40, 1, 0.95, 0.85, 0.2 * k},
                {0.75, 1, 1, 1, 1.0 * k},
                {1.0, 1, 1, 1, 1.0 * k}};
    }
    if (name == "mri") {
        const double k = scale * 5.0;
        return {{0.0, 0, 0, 0, 0},
                {0.15, 0.3, 0.3, 0.35, 0},
                {0.5, 0.75, 0.72, 0.7, 0.3 * k},
                {1.0, 1, 1, 1, 1.0 * k}};
    }
    if (name == "ml-band") {
        // The band of samples/tf_ml_band.txt around the Marschner-Lobb function's iso-value 0.5,
        // the same points as fractions of the range (vdbmarch bench's default, over 0..1).
        return {{0.00, 0.2, 0.4, 1.0, 0.0},         {0.40, 0.2, 0.4, 1.0, 0.0},
                {0.44, 0.3, 0.5, 1.0, 0.5 * scale}, {0.47, 1.0, 1.0, 1.0, 2.0 * scale},
                {0.50, 1.0, 0.5, 0.1, 4.0 * scale}, {0.54, 1.0, 0.5, 0.1, 2.0 * scale},
                {0.58, 1.0, 0.5, 0.1, 0.0},         {1.00, 1.0, 0.5, 0.1, 0.0}};
    }
    return {};
}
}  // namespace

void TransferFunction::lookup(double v, double out[4]) const {
    filters::tfLookup(filters::TfTable{table.data(), lo, 1.0 / (hi - lo), size()}, v, out);
}

double TransferFunction::maxSigma(double a, double b) const {
    const int n = size();
    auto index = [&](double v) {
        const double u = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
        return u * (n - 1);
    };
    const int i0 = static_cast<int>(std::floor(index(a)));
    const int i1 = static_cast<int>(std::ceil(index(b)));
    double m = 0.0;
    for (int i = std::max(0, i0); i <= std::min(n - 1, i1); ++i) {
        m = std::max(m, static_cast<double>(table[4 * i + 3]));
    }
    return m;
}

const std::vector<std::string>& transferPresets() {
    static const std::vector<std::string> names{"density", "heat", "ct", "mri", "ml-band"};
    return names;
}

bool isTransferPreset(const std::string& name) {
    const std::vector<std::string>& names = transferPresets();
    return std::find(names.begin(), names.end(), name) != names.end();
}

std::string transferPresetNames() {
    std::string list;
    for (const std::string& name : transferPresets())
        list += (list.empty() ? "" : ", ") + name;
    return list;
}

TransferFunction makeTransferPreset(const std::string& name, double lo, double hi, double scale) {
    if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
        MC_THROW(InputError, "transfer function range [", lo, ", ", hi, "] is empty");
    }
    if (!(scale >= 0.0)) {
        MC_THROW(InputError, "--density-scale ", scale, " must be zero or positive");
    }
    const std::vector<ControlPoint> pts = presetPoints(name, lo, hi, scale);
    if (pts.empty()) {
        MC_THROW(InputError, "--transfer '", name,
                 "' is neither a file nor a preset (accepted: ", transferPresetNames(),
                 ", or a file path)");
    }
    TransferFunction tf;
    tf.name = name;
    tf.lo = lo;
    tf.hi = hi;
    tf.table = tabulate(pts);
    return tf;
}

TransferFunction loadTransferFunction(const std::string& path,
                                      std::optional<std::pair<double, double>> range,
                                      double scale) {
    std::ifstream in(path);
    if (!in)
        MC_THROW(InputError, "cannot open transfer function file '", path, "'");
    std::vector<std::array<double, 5>> rows;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos)
            line.resize(hash);
        std::istringstream s(line);
        std::array<double, 5> row{};
        if (!(s >> row[0]))
            continue;  // blank line
        if (!(s >> row[1] >> row[2] >> row[3] >> row[4])) {
            MC_THROW(InputError, path, ":", lineNo, ": expected 'value r g b sigma'");
        }
        std::string extra;
        if (s >> extra)
            MC_THROW(InputError, path, ":", lineNo, ": unexpected '", extra, "'");
        for (double x : row) {
            if (!std::isfinite(x))
                MC_THROW(InputError, path, ":", lineNo, ": non-finite number");
        }
        if (row[4] < 0 || row[1] < 0 || row[2] < 0 || row[3] < 0) {
            MC_THROW(InputError, path, ":", lineNo, ": colour and sigma must not be negative");
        }
        if (!rows.empty() && !(row[0] > rows.back()[0])) {
            MC_THROW(InputError, path, ":", lineNo, ": values must increase");
        }
        rows.push_back(row);
    }
    if (rows.size() < 2)
        MC_THROW(InputError, path, ": needs at least two control points");
    TransferFunction tf;
    tf.name = path;
    const double first = rows.front()[0], last = rows.back()[0];
    if (range) {
        tf.lo = range->first;
        tf.hi = range->second;
        if (!(tf.hi > tf.lo))
            MC_THROW(InputError, "--tf-range is empty");
    } else {
        tf.lo = first;
        tf.hi = last;
    }
    std::vector<ControlPoint> pts;
    for (const auto& r : rows) {
        const double u = range ? r[0] : (r[0] - first) / (last - first);
        pts.push_back({u, r[1], r[2], r[3], r[4] * scale});
    }
    // With --tf-range the points are fractions; keep them inside [0, 1].
    if (range && (pts.front().u < 0.0 || pts.back().u > 1.0)) {
        MC_THROW(InputError, path, ": with --tf-range, control point values must lie in [0, 1]");
    }
    if (range && pts.front().u > 0.0)
        pts.insert(pts.begin(),
                   {0.0, pts.front().r, pts.front().g, pts.front().b, pts.front().sigma});
    if (range && pts.back().u < 1.0)
        pts.push_back({1.0, pts.back().r, pts.back().g, pts.back().b, pts.back().sigma});
    tf.table = tabulate(pts);
    return tf;
}

}  // namespace vdbmarch::render
