// 1D transfer functions: data value -> emitted colour (r, g, b) and extinction sigma (per voxel
// of index-space path length), as a table the device interpolates linearly
// (mc_tf_lookup in filters/transfer_shared.h). Values outside the table's range clamp to its
// ends.
//
// Presets (the range defaults to the grid's value range [min(0, vmin), vmax]):
//   density  white emission, sigma = scale * v (linear in the value: the vdb_render model)
//   heat     black-red-yellow-white emission ramp, sigma = scale * v
//   ct       for CT normalised to [0,1]: transparent air, faint skin, opaque white bone
//   mri      grey ramp with a soft onset, for MRI normalised to [0,1]
//
// File format (text, one control point a line, '#' starts a comment):
//   value  r  g  b  sigma
// Values increase strictly; between control points the table interpolates linearly. The
// table's range is [first value, last value] unless --tf-range overrides it (then the control
// point values are read as fractions of that range, 0 to 1).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::render {

/// Largest extinction a table holds, per voxel: larger ones (a huge --density-scale) are
/// capped here. Opaque in practice: a segment of 1e-20 voxel already has an optical depth of
/// 1e10.
constexpr double kSigmaOpaque = 1e30;

struct TransferFunction {
    std::string name;
    double lo = 0.0, hi = 1.0;  ///< value range the table spans
    std::vector<float> table;   ///< 4 floats an entry: r, g, b, sigma

    int size() const { return static_cast<int>(table.size() / 4); }
    /// The shared lookup (filters/transfer_shared.h) in double precision.
    void lookup(double v, double out[4]) const;
    /// Largest sigma over the value range [a, b] (to skip bricks it makes transparent).
    double maxSigma(double a, double b) const;
};

/// The presets' names, in the order help texts list them.
const std::vector<std::string>& transferPresets();
/// True when `name` is a preset's name.
bool isTransferPreset(const std::string& name);
/// Names of the presets, comma-separated.
std::string transferPresetNames();

/// A preset over [lo, hi] with extinction scale `scale`. Throws InputError for unknown names.
TransferFunction makeTransferPreset(const std::string& name, double lo, double hi, double scale);

/// Reads a transfer function file; `range` maps its values as fractions of [lo, hi]. `scale`
/// multiplies every sigma. Throws InputError naming the file and line on a bad file.
TransferFunction loadTransferFunction(const std::string& path,
                                      std::optional<std::pair<double, double>> range,
                                      double scale);

}  // namespace vdbmarch::render
