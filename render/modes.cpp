#include "render/modes.h"

#include "base/errors.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace vdbmarch::render {

namespace {
const std::pair<RenderMode, const char*> kModes[] = {
    {RenderMode::Dvr, "dvr"}, {RenderMode::Mip, "mip"}, {RenderMode::Iso, "iso"}};
const std::pair<SurfaceShader, const char*> kShaders[] = {{SurfaceShader::Phong, "phong"},
                                                          {SurfaceShader::Diffuse, "diffuse"},
                                                          {SurfaceShader::Matte, "matte"},
                                                          {SurfaceShader::Normal, "normal"},
                                                          {SurfaceShader::Position, "position"}};

std::string exact(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}
}  // namespace

const char* modeName(RenderMode mode) {
    for (const auto& [m, name] : kModes) {
        if (m == mode)
            return name;
    }
    return "?";
}

RenderMode parseMode(const std::string& name) {
    for (const auto& [m, n] : kModes) {
        if (name == n)
            return m;
    }
    MC_THROW(InputError, "--mode '", name, "' is not known (accepted: dvr, mip, iso)");
}

const char* shaderName(SurfaceShader shader) {
    for (const auto& [s, name] : kShaders) {
        if (s == shader)
            return name;
    }
    return "?";
}

SurfaceShader parseShader(const std::string& name) {
    for (const auto& [s, n] : kShaders) {
        if (name == n)
            return s;
    }
    MC_THROW(InputError, "--shader '", name,
             "' is not known (accepted: phong, diffuse, matte, normal, position)");
}

double ModePlan::depthTau() const {
    return -std::log1p(-depthOpacity);
}

ModePlan planMode(const openvdb::FloatGrid& grid,
                  std::optional<RenderMode> mode,
                  std::optional<double> isovalue,
                  SurfaceShader shader,
                  double depthOpacity,
                  double tfLo,
                  double tfHi,
                  double tfPeakSigma) {
    if (!(depthOpacity > 0.0 && depthOpacity < 1.0)) {
        MC_THROW(InputError, "--depth-opacity ", depthOpacity, " must lie in (0, 1)");
    }
    ModePlan p;
    p.levelSet = grid.getGridClass() == openvdb::GRID_LEVEL_SET;
    p.mode = mode.value_or(p.levelSet ? RenderMode::Iso : RenderMode::Dvr);
    p.insideSign = p.levelSet ? -1.0 : 1.0;
    p.background = static_cast<double>(grid.background());
    p.depthOpacity = depthOpacity;
    p.shader = shader;
    p.mipAlphaScale = tfPeakSigma > 0.0 ? 1.0 / tfPeakSigma : 0.0;
    p.isovalue = isovalue.value_or(p.levelSet ? 0.0 : 0.5 * (tfLo + tfHi));
    if (!std::isfinite(p.isovalue)) {
        MC_THROW(InputError, "--isovalue ", p.isovalue, " must be a finite value");
    }
    if (p.mode == RenderMode::Iso && p.insideSign * (p.background - p.isovalue) >= 0.0) {
        MC_THROW(InputError, "--isovalue ", p.isovalue, " puts the grid's background ",
                 p.background, " inside the surface (accepted: ", p.levelSet ? "below" : "above",
                 " the background for a ", p.levelSet ? "level set" : "fog volume", ")");
    }
    return p;
}

void setSurfaceShading(McShading& shading,
                       SurfaceShader shader,
                       const openvdb::math::Transform& transform,
                       const openvdb::Coord& origin,
                       const openvdb::BBoxd& worldBox) {
    shading.shader = static_cast<mc_i32>(shader);
    const openvdb::Vec3d o = transform.indexToWorld(origin);
    const openvdb::Vec3d e = worldBox.isSorted() ? worldBox.extents() : openvdb::Vec3d(1.0);
    const openvdb::Vec3d mn = worldBox.isSorted() ? worldBox.min() : openvdb::Vec3d(0.0);
    for (int r = 0; r < 3; ++r) {
        const double inv = e[r] > 0.0 ? 1.0 / e[r] : 0.0;
        // world = o + M p for p relative to the origin: the columns of M are the images of the
        // index axes.
        for (int c = 0; c < 3; ++c) {
            openvdb::Vec3d axis(0.0);
            axis[c] = 1.0;
            const openvdb::Vec3d image = transform.indexToWorld(origin.asVec3d() + axis) - o;
            shading.positionColour[4 * r + c] = static_cast<float>(image[r] * inv);
        }
        shading.positionColour[4 * r + 3] = static_cast<float>((o[r] - mn[r]) * inv);
    }
}

void setDeviceMode(McFrame& frame, const ModePlan& plan) {
    frame.mode = static_cast<mc_i32>(plan.mode);
    // A ray has stopped once acc[3] > tauMax, in every mode: iso rays at their hit (acc[3]
    // goes from 0 to 1), mip rays never; dvr keeps the cutoff's optical depth.
    if (plan.mode == RenderMode::Iso)
        frame.tauMax = 0.5f;
    else if (plan.mode == RenderMode::Mip)
        frame.tauMax = std::numeric_limits<float>::infinity();
    frame.isovalue = static_cast<float>(plan.isovalue);
    frame.insideSign = static_cast<float>(plan.insideSign);
    frame.background = static_cast<float>(plan.background);
    frame.depthTau = static_cast<float>(plan.depthTau());
    frame.mipAlphaScale = static_cast<float>(plan.mipAlphaScale);
}

// In place and in parallel: a new RGBA vector's first touch and dvr's expm1, on one thread,
// left the other core idle between the last kernel and the write (docs/BENCHMARKS.md).
io::Image imageFromAccumulators(std::vector<float> acc,
                                const std::vector<float>& aux,
                                int width,
                                int height,
                                const ModePlan& plan) {
    io::Image image;
    image.width = width;
    image.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * height;
    MC_CHECK(acc.size() == 4 * n);
    image.rgba = std::move(acc);
    image.depth.assign(n, std::numeric_limits<float>::infinity());
    const bool hasAux = aux.size() == 4 * n;
    const auto convert = [&](std::size_t i) {
        float* out = &image.rgba[4 * i];  // the pixel's accumulator, then its RGBA
        if (plan.mode == RenderMode::Dvr) {
            out[3] = static_cast<float>(-std::expm1(-static_cast<double>(out[3])));
        } else if (plan.mode == RenderMode::Iso && out[3] == 0.0f) {
            // No hit: before it the colour slots hold the previous sample's gradient.
            out[0] = out[1] = out[2] = 0.0f;
        }
        // iso: only hits have a depth; mip: only a maximum that shows (alpha > 0), so that
        // samples of the background do not give one.
        const bool shows = plan.mode == RenderMode::Dvr || out[3] > 0.0f;
        if (hasAux && aux[4 * i + 2] != 0.0f && shows)
            image.depth[i] = aux[4 * i + 1];
    };
    tbb::parallel_for(std::size_t{0}, n, convert);
    return image;
}

void addModeAttributes(io::Image& image, const ModePlan& plan) {
    image.attributes["vdbmarch:mode"] = modeName(plan.mode);
    image.attributes["vdbmarch:grid-class"] = plan.levelSet ? "level set" : "fog volume";
    if (plan.mode == RenderMode::Iso) {
        image.attributes["vdbmarch:isovalue"] = exact(plan.isovalue);
        image.attributes["vdbmarch:shader"] = shaderName(plan.shader);
        image.attributes["vdbmarch:depth"] =
            "depth of the isosurface hit, world units along "
            "the view axis; inf: no hit";
    } else if (plan.mode == RenderMode::Mip) {
        image.attributes["vdbmarch:depth"] =
            "depth of the sample of largest value, world units along the view axis; inf: none "
            "or transparent";
    } else {
        image.attributes["vdbmarch:depth-opacity"] = exact(plan.depthOpacity);
        image.attributes["vdbmarch:depth"] =
            "depth at which the accumulated opacity reaches "
            "vdbmarch:depth-opacity, world units along the "
            "view axis; inf: never";
    }
}

}  // namespace vdbmarch::render
