#include "distributed/composite.h"

#include <cmath>

namespace vdbmarch::distributed {

void compositeOver(const CompositeRule& rule, const float* front, float* back, std::size_t pixels) {
    for (std::size_t i = 0; i < pixels; ++i) {
        const float* f = front + kPixelFloats * i;
        float* b = back + kPixelFloats * i;
        const float *fAcc = f, *fAux = f + 4;
        float *bAcc = b, *bAux = b + 4;
        if (rule.mode == render::RenderMode::Dvr) {
            // Most pixels of a partial are empty (the domain covers part of the screen): an
            // empty side leaves the other as it is, which the sums below would give too.
            const bool frontEmpty = fAcc[0] == 0.0f && fAcc[1] == 0.0f && fAcc[2] == 0.0f &&
                                    fAcc[3] == 0.0f && fAux[2] == 0.0f;
            if (frontEmpty)
                continue;
            const bool backEmpty = bAcc[0] == 0.0f && bAcc[1] == 0.0f && bAcc[2] == 0.0f &&
                                   bAcc[3] == 0.0f && bAux[2] == 0.0f;
            if (backEmpty || !(fAcc[3] <= rule.tauMax)) {
                for (int c = 0; c < kPixelFloats; ++c)
                    b[c] = f[c];
                continue;
            }
            const double T = std::exp(-static_cast<double>(fAcc[3]));
            for (int c = 0; c < 3; ++c)
                bAcc[c] = static_cast<float>(fAcc[c] + T * static_cast<double>(bAcc[c]));
            bAcc[3] = static_cast<float>(static_cast<double>(fAcc[3]) + bAcc[3]);
            bAux[0] = 0.0f;
            if (fAux[2] != 0.0f) {
                bAux[1] = fAux[1];
                bAux[2] = fAux[2];
            }
        } else if (rule.mode == render::RenderMode::Mip) {
            // As the kernel: a sample replaces the maximum when none was taken, when it is
            // larger, or when the maximum is not a number; of equal ones the first stays.
            const bool backWins =
                bAux[2] != 0.0f && (fAux[2] == 0.0f || bAux[3] > fAux[3] || fAux[3] != fAux[3]);
            if (!backWins) {
                for (int c = 0; c < kPixelFloats; ++c)
                    b[c] = f[c];
            }
        } else {
            // acc[3] is 1 after a hit, 0 before it.
            if (fAcc[3] != 0.0f) {
                for (int c = 0; c < kPixelFloats; ++c)
                    b[c] = f[c];
            }
        }
    }
}

}  // namespace vdbmarch::distributed
