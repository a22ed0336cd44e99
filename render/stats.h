// Render statistics as text for --stats and as JSON for --stats-json. The JSON keys are an
// interface: scripts read them, so keep their names.
#pragma once

#include "render/renderer.h"

#include <string>

namespace vdbmarch::render {

/// Phases measured outside renderFrame (opening the file, writing the image).
struct OuterTimes {
    double openSeconds = 0.0;
    double writeSeconds = 0.0;
    double totalSeconds = 0.0;
};

std::string statsText(const RenderStats& stats, const OuterTimes& outer);
std::string statsJson(const RenderStats& stats, const OuterTimes& outer);

}  // namespace vdbmarch::render
