// The rendered image and how it is written: OpenEXR (float or half), PNG preview, PPM.
// Writes are atomic: a temporary file in the target's folder is renamed over the target only
// once it is complete, so a failed run never truncates or destroys an existing file.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vdbmarch::io {

/// RGBA image, row-major, top row first; colour is premultiplied by alpha (as EXR expects).
struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgba;   ///< 4 * width * height
    std::vector<float> depth;  ///< optional, width * height; empty when not rendered
    /// Written as string attributes into the EXR header (render settings).
    std::map<std::string, std::string> attributes;

    float* pixel(int x, int y) { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
    const float* pixel(int x, int y) const {
        return &rgba[4 * (static_cast<size_t>(y) * width + x)];
    }
};

enum class ExrPixelType { Float, Half };

/// OpenEXR's compression methods, by the names `--exr-compression` takes (exrCompressionNames).
/// none, rle, zips, zip and piz are lossless for float channels; pxr24 rounds floats to 24
/// bits; b44, b44a, dwaa and dwab are lossy for half channels and store float ones as they are
/// (b44) or lossily (dwa).
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };
/// The method named `name`; InputError listing the names for anything else.
ExrCompression parseExrCompression(const std::string& name);
const char* exrCompressionName(ExrCompression c);
/// "none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab".
std::string exrCompressionNames();

/// The default EXR compression: zip (deflate in blocks of 16 scan lines) at kDefaultZipLevel.
/// Lossless, read by every EXR reader, and its blocks are compressed on OpenEXR's threads; at
/// level 1 it writes a 1920x1080 frame several times faster than at zlib's default level for
/// a file a few per cent larger (docs/BENCHMARKS.md, "Fast output").
inline constexpr ExrCompression kDefaultExrCompression = ExrCompression::Zip;
/// Deflate level of EXR zip/zips and PNG: 1, the fastest that still compresses.
inline constexpr int kDefaultZipLevel = 1;

/// Linear RGB, as the rendered colour.
using Rgb = std::array<float, 3>;

struct WriteOptions {
    ExrPixelType exrType = ExrPixelType::Float;
    /// PNG and PPM: the colour the image is composited over (premultiplied colour + (1 - alpha)
    /// * background, then sRGB), which makes them opaque (PNG without alpha). EXR ignores it
    /// and keeps alpha. Empty: PNG keeps straight alpha, PPM is the colour over black.
    std::optional<Rgb> background;
    ExrCompression exrCompression = kDefaultExrCompression;
    /// Deflate level (0: store, 1 fastest to 9 smallest) of EXR zip/zips and of PNG.
    int zipLevel = kDefaultZipLevel;
};

/// Throws InputError for an extension it does not know, IoError when the folder cannot be
/// written (checked without leaving any file behind). Call before a long render.
void checkWritable(const std::string& path);

/// Writes by extension: .exr (RGBA [+ Z]), .png (8-bit sRGB, RGB over options.background, or
/// with straight alpha when there is none), .ppm (8-bit sRGB over the background, else over
/// black). Throws IoError on failure; the target is then untouched.
void writeImage(const std::string& path, const Image& image, const WriteOptions& options);
/// The same with no background.
void writeImage(const std::string& path,
                const Image& image,
                ExrPixelType exrType = ExrPixelType::Float);

/// Writes the image to each of `paths` at the same time (as writeImage each). The files are
/// renamed into place only once all are complete: when one fails, none of the targets is
/// touched and the first failure is thrown.
void writeImages(const std::vector<std::string>& paths,
                 const Image& image,
                 const WriteOptions& options);

/// Reads an EXR written by writeImage (used by tests and the bench tool).
Image readExr(const std::string& path);

}  // namespace vdbmarch::io
