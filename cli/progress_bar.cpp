#include "cli/progress_bar.h"

#include <cstdio>
#include <unistd.h>

namespace vdbmarch::cli {

ProgressBar::ProgressBar(bool wanted) : mEnabled(wanted && isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
    done();
}

void ProgressBar::update(const render::RenderProgress& p) {
    if (!mEnabled || p.layers == 0)
        return;
    const bool last = p.layersDone >= p.layers;
    if (!last && mLastDraw >= 0.0 && p.seconds - mLastDraw < 0.1)
        return;
    mLastDraw = p.seconds;
    const double f = static_cast<double>(p.layersDone) / static_cast<double>(p.layers);
    constexpr int kWidth = 30;
    char bar[kWidth + 1];
    const int filled = static_cast<int>(f * kWidth);
    for (int i = 0; i < kWidth; ++i)
        bar[i] = i < filled ? '=' : (i == filled ? '>' : ' ');
    bar[kWidth] = '\0';
    // Time left from the rate so far: layers differ in size, so this is a rough guide.
    const double left = f > 0.0 ? p.seconds * (1.0 - f) / f : 0.0;
    std::fprintf(stderr, "\r[%s] layer %llu/%llu, bricks %llu/%llu, %.1f MiB up, %.1f s left  ",
                 bar, static_cast<unsigned long long>(p.layersDone),
                 static_cast<unsigned long long>(p.layers),
                 static_cast<unsigned long long>(p.bricksDone),
                 static_cast<unsigned long long>(p.bricks), p.bytesUploaded / 1048576.0, left);
    std::fflush(stderr);
    mDrawn = true;
}

void ProgressBar::done() {
    if (!mDrawn)
        return;
    std::fprintf(stderr, "\r%*s\r", 100, "");
    std::fflush(stderr);
    mDrawn = false;
}

}  // namespace vdbmarch::cli
