// What the tuning sweep and the accuracy benchmark both report: the median of repeated timings,
// and counts with their nouns.
#pragma once

#include <string>
#include <vector>

namespace vdbmarch::tools {

/// The median of `values` (the mean of the middle two for an even count); `values` is not empty.
double median(std::vector<double> values);

/// "1 render", "3 renders": `n` and the noun that fits it.
std::string plural(long long n, const char* one, const char* many);

}  // namespace vdbmarch::tools
