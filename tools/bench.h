// vdbmarch bench: error against run time. Renders one scene with each value filter, each
// kernel path and each step on the device, compares every image with a reference and times
// the renders.
//
// References:
//  - a field known in closed form (Marschner-Lobb): tools/analytic_reference.h, one reference
//    for every filter, computed at a quadrature step h (kAnalyticStep unless asked) and at h/2;
//    the h/2 image is the reference and the largest change between the two is reported.
//  - any other grid: the C++ reference renderer (double precision, no bricks) with the same
//    filter at a fine step (`referenceStep`), optionally supersampled S x S per pixel and
//    averaged; it measures the error the step and the device's float arithmetic add to each
//    filter, not the filter's own error (the true field is unknown).
//
// Errors are over the premultiplied colour channels (RMSE, max abs, PSNR with peak 1) and,
// separately, over alpha.
#pragma once

#include "device/context.h"
#include "device/program.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "io/image.h"
#include "render/renderer.h"
#include "tools/analytic_reference.h"

#include <openvdb/openvdb.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vdbmarch::tools {

struct ImageError {
    double rmse = 0.0, maxAbs = 0.0, psnr = 0.0;  ///< colour channels
    double alphaRmse = 0.0, alphaMaxAbs = 0.0, alphaPsnr = 0.0;
};

/// Compares an image with a reference of the same size. PSNR is 10 log10(1 / MSE) (infinite
/// for identical images). Throws InputError when the sizes differ.
ImageError compareImages(const io::Image& image, const io::Image& reference);

struct BenchOptions {
    std::string scene;            ///< name in the report
    render::RenderSettings base;  ///< camera, transfer function, cutoff; filter/step/path vary
    std::vector<filters::FilterKind> filters{filters::FilterKind::Trilinear,
                                             filters::FilterKind::CatmullRom,
                                             filters::FilterKind::BSpline};
    std::vector<device::Path> paths{device::Path::Direct, device::Path::Lockstep,
                                    device::Path::March};
    std::vector<double> steps{2.0, 1.0, 0.5, 0.25};
    int repeats = 3;
    /// The scene's field in closed form, if it has one.
    std::optional<AnalyticField> analytic;
    /// Analytic reference: its quadrature step (0: kAnalyticStep); it is also computed at half
    /// of it, and the finer one is used. Grid reference: its sampling step (0: the smallest
    /// benched step / 4).
    double referenceStep = 0.0;
    int supersample = 1;  ///< grid reference: S x S rays per pixel
    std::function<void(const std::string&)> progress;
};

struct BenchRun {
    filters::FilterKind filter = filters::FilterKind::Trilinear;
    double step = 1.0;
    device::Path path = device::Path::Lockstep;
    ImageError error;
    std::vector<double> times;  ///< frame wall seconds per repeat, without program builds
    double median = 0.0;
};

/// A filter's render at one step (the first path's; the paths give the same image).
struct BenchImage {
    filters::FilterKind filter;
    double step;
    io::Image image;
};

struct BenchReport {
    std::string scene, device;
    std::string reference;          ///< how the reference was made, in words
    double referenceStep = 0.0;     ///< its quadrature / sampling step, index voxels
    double referenceChange = -1.0;  ///< analytic: max change when the step is halved
    std::vector<BenchRun> runs;     ///< filter-major, then step, then path
    std::vector<BenchImage> images;
    /// The reference per filter (analytic: the same image for each).
    std::vector<std::pair<filters::FilterKind, io::Image>> references;
};

/// Throws InputError for a filter that is not a value filter (trilinear, catmull-rom,
/// bspline, bilateral), empty lists or repeats < 1.
BenchReport runBench(const openvdb::FloatGrid& grid,
                     const BenchOptions& options,
                     device::Context& context,
                     device::ProgramCache& programs);

/// The size of a run, known before it starts (`vdbmarch bench` prints it first): each filter,
/// step and path rendered once untimed and `repeats` times timed on the device, after the
/// references (analytic: two host renders, at h and h/2; otherwise one host render per
/// filter with the C++ reference renderer, S x S rays a pixel at a fine step: the slow part).
struct BenchEstimate {
    int configurations = 0;  ///< filters x steps x paths
    int repeats = 0;
    long long deviceRenders = 0;  ///< configurations x (repeats + 1)
    int referenceRenders = 0;
    bool analytic = false;
    int supersample = 1;
};
BenchEstimate estimateBench(const BenchOptions& options);
/// One line, e.g. "36 configurations (filters x steps x paths) x (3 repeats + 1 untimed) =
/// 144 device renders, plus 2 analytic reference renders on the host".
std::string describeEstimate(const BenchEstimate& estimate);

/// Table per scene: one row per filter and step, error columns, then the median time of each
/// path.
std::string benchTable(const BenchReport& report);
std::string benchCsv(const BenchReport& report);
std::string benchJson(const BenchReport& report);

/// The runs no other run beats on both counts (a median time and a colour RMSE each at most
/// its own, one of them smaller): indices into `runs`, fastest first.
std::vector<std::size_t> paretoFront(const std::vector<BenchRun>& runs);
/// The colour a filter's label and points have in the figure.
const float* benchFilterColour(filters::FilterKind kind);

/// A figure like the paper's Figure 1: the top row holds the reference and each filter's render
/// at `step` (over black), the middle row the error maps (largest channel difference times
/// `gain`, on a black-red-yellow-white ramp) under each render, and a strip of labels under
/// each column (the filter, the step, the colour RMSE, the fastest path's median time). On
/// the right, every run's RMSE against its median time (log scales, a colour per filter) with
/// the Pareto front joined, and under it the legend. Throws InputError when `step` was not
/// benched.
io::Image benchFigure(const BenchReport& report, double step, double gain);

}  // namespace vdbmarch::tools
