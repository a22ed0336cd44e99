// A one-line progress bar on stderr for long renders: layers done, bricks, bytes uploaded and
// the time left. Draws only on a terminal; redraws at most ten times a second.
#pragma once

#include "render/renderer.h"

namespace vdbmarch::cli {

class ProgressBar {
  public:
    /// Enabled only when `wanted` and stderr is a terminal.
    explicit ProgressBar(bool wanted);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    bool enabled() const { return mEnabled; }
    void update(const render::RenderProgress& p);
    /// Clears the line (the bar never stays on screen).
    void done();

  private:
    bool mEnabled = false;
    bool mDrawn = false;
    double mLastDraw = -1.0;
};

}  // namespace vdbmarch::cli
