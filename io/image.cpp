#include "io/image.h"

#include "base/errors.h"
#include "io/atomic_file.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <png.h>
#include <thread>
#include <unistd.h>

namespace vdbmarch::io {

namespace {

namespace fs = std::filesystem;

enum class Format { Exr, Png, Ppm };

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

/// Format by extension (case-insensitive); InputError for anything else.
Format formatOf(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".exr")
        return Format::Exr;
    if (ext == ".png")
        return Format::Png;
    if (ext == ".ppm")
        return Format::Ppm;
    if (ext.empty()) {
        MC_THROW(InputError, "no image format extension on '", path, "' (use .exr, .png or .ppm)");
    }
    MC_THROW(InputError, "unknown image format '", fs::path(path).extension().string(), "' for '",
             path, "' (use .exr, .png or .ppm)");
}

[[noreturn]] void throwCannotWrite(const std::string& path, const std::string& reason) {
    MC_THROW(IoError, "cannot write '", path, "': ", reason);
}

/// A name next to the target for the write probe, unique within and across processes.
std::string probePathFor(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    return detail::concat(path, ".probe-", ::getpid(), "-", counter.fetch_add(1));
}

/// The folder the target goes into and the target itself (if it exists) allow a write.
void checkTarget(const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (fs::is_directory(st))
        throwCannotWrite(path, "is a directory");
    fs::path parent = fs::path(path).parent_path();
    if (parent.empty())
        parent = ".";
    const fs::file_status pst = fs::status(parent, ec);
    if (!fs::exists(pst))
        throwCannotWrite(path, std::strerror(ENOENT));
    if (!fs::is_directory(pst))
        throwCannotWrite(path, std::strerror(ENOTDIR));
}

float clamp01(float v) {
    if (!(v > 0.0f))
        return 0.0f;  // also NaN
    return v < 1.0f ? v : 1.0f;
}

std::uint8_t toByte(float v01) {
    return static_cast<std::uint8_t>(std::lround(v01 * 255.0f));
}

/// Linear to the sRGB transfer curve, 8 bits.
std::uint8_t linearToSrgb8(float linear) {
    const float c = clamp01(linear);
    const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return toByte(clamp01(s));
}

/// 8-bit sRGB. Over a background the premultiplied colour is composited over it in linear
/// light (C + (1 - a) B) and the result is opaque. Otherwise, with an alpha channel (PNG) the
/// colour is un-premultiplied, as PNG stores straight alpha, so viewers composite it correctly
/// over any background; without (PPM) it is the premultiplied colour, i.e. over black.
std::vector<std::uint8_t> toSrgb8(const Image& image,
                                  int channels,
                                  const std::optional<Rgb>& background) {
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    std::vector<std::uint8_t> out(n * channels);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const float* p = &image.rgba[4 * i];
                std::uint8_t* o = &out[channels * i];
                const float a = clamp01(p[3]);
                if (background) {
                    for (int c = 0; c < 3; ++c)
                        o[c] = linearToSrgb8(p[c] + (1.0f - a) * (*background)[c]);
                    continue;
                }
                // Below half an 8-bit step of alpha the colour is invisible.
                const float scale = channels == 4 ? (a > 1.0f / 510.0f ? 1.0f / a : 0.0f) : 1.0f;
                for (int c = 0; c < 3; ++c)
                    o[c] = linearToSrgb8(p[c] * scale);
                if (channels == 4)
                    o[3] = toByte(a);
            }
        });
    return out;
}

Imf::Compression imfCompression(ExrCompression c) {
    switch (c) {
        case ExrCompression::None:
            return Imf::NO_COMPRESSION;
        case ExrCompression::Rle:
            return Imf::RLE_COMPRESSION;
        case ExrCompression::Zips:
            return Imf::ZIPS_COMPRESSION;
        case ExrCompression::Zip:
            return Imf::ZIP_COMPRESSION;
        case ExrCompression::Piz:
            return Imf::PIZ_COMPRESSION;
        case ExrCompression::Pxr24:
            return Imf::PXR24_COMPRESSION;
        case ExrCompression::B44:
            return Imf::B44_COMPRESSION;
        case ExrCompression::B44a:
            return Imf::B44A_COMPRESSION;
        case ExrCompression::Dwaa:
            return Imf::DWAA_COMPRESSION;
        case ExrCompression::Dwab:
            return Imf::DWAB_COMPRESSION;
    }
    return Imf::ZIP_COMPRESSION;
}

constexpr ExrCompression kAllCompressions[] = {
    ExrCompression::None, ExrCompression::Rle,   ExrCompression::Zips, ExrCompression::Zip,
    ExrCompression::Piz,  ExrCompression::Pxr24, ExrCompression::B44,  ExrCompression::B44a,
    ExrCompression::Dwaa, ExrCompression::Dwab};

// OpenEXR compresses (and reads) blocks of scan lines on its own thread pool, which is empty
// until it is given threads.
void useExrThreads() {
    static std::once_flag once;
    std::call_once(once, [] {
        Imf::setGlobalThreadCount(
            static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    });
}

void writeExrFile(const std::string& tmp, const Image& image, const WriteOptions& options) {
    const ExrPixelType type = options.exrType;
    useExrThreads();
    const int w = image.width;
    const int h = image.height;
    const bool half = type == ExrPixelType::Half;
    const Imf::PixelType rgbaType = half ? Imf::HALF : Imf::FLOAT;

    // Our own stream, so that errors at the very end (closing, a full disk) are seen too.
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os)
        throw std::runtime_error(std::strerror(errno));

    Imf::Header header(w, h);
    header.compression() = imfCompression(options.exrCompression);
    header.zipCompressionLevel() = options.zipLevel;
    for (const char* c : {"R", "G", "B", "A"})
        header.channels().insert(c, Imf::Channel(rgbaType));
    const bool hasDepth = !image.depth.empty();
    if (hasDepth)
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
    for (const auto& [name, value] : image.attributes) {
        header.insert(name, Imf::StringAttribute(value));
    }

    // Half data needs its own buffer; float data is taken as it is.
    std::vector<Imath::half> halves;
    Imf::FrameBuffer fb;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    if (half) {
        halves.resize(4 * n);
        for (std::size_t i = 0; i < 4 * n; ++i)
            halves[i] = Imath::half(image.rgba[i]);
        char* base = reinterpret_cast<char*>(halves.data());
        const std::size_t xs = 4 * sizeof(Imath::half);
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) {
            fb.insert(names[c], Imf::Slice(Imf::HALF, base + c * sizeof(Imath::half), xs, xs * w));
        }
    } else {
        char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgba.data()));
        const std::size_t xs = 4 * sizeof(float);
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) {
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, xs * w));
        }
    }
    if (hasDepth) {
        char* zbase = reinterpret_cast<char*>(const_cast<float*>(image.depth.data()));
        fb.insert("Z", Imf::Slice(Imf::FLOAT, zbase, sizeof(float), sizeof(float) * w));
    }

    {
        Imf::StdOFStream out(os, tmp.c_str());
        Imf::OutputFile file(out, header);
        file.setFrameBuffer(fb);
        file.writePixels(h);
    }
    os.flush();
    os.close();
    if (!os)
        throw std::runtime_error("write failed");
}

void closeChecked(std::FILE* f) {
    const bool flushed = std::fflush(f) == 0;
    const int flushErr = errno;
    if (std::fclose(f) != 0 || !flushed) {
        throw std::runtime_error(std::strerror(flushed ? errno : flushErr));
    }
}

struct PngErrorState {
    char message[256] = "";
};

extern "C" void pngOnError(png_structp png, png_const_charp message) {
    auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
    std::snprintf(state->message, sizeof state->message, "%s", message);
    png_longjmp(png, 1);
}

extern "C" void pngOnWarning(png_structp, png_const_charp) {}

// Every libpng call, in a function with no C++ object to unwind: libpng's errors longjmp back
// to its setjmp. The rows are filtered with Sub alone: libpng's default tries all five filters
// on every row, which costs more than deflate at level 1 itself (docs/BENCHMARKS.md, "Fast
// output"). An sRGB chunk, as libpng's simplified API writes for 8-bit data.
bool writePngRows(std::FILE* f,
                  png_uint_32 width,
                  png_uint_32 height,
                  int channels,
                  const std::uint8_t* pixels,
                  int level,
                  PngErrorState* error) {
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, error, pngOnError, pngOnWarning);
    if (!png) {
        std::snprintf(error->message, sizeof error->message, "out of memory");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        std::snprintf(error->message, sizeof error->message, "out of memory");
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_init_io(png, f);
    png_set_compression_level(png, level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, width, height, 8,
                 channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    const std::size_t stride = static_cast<std::size_t>(width) * channels;
    for (png_uint_32 y = 0; y < height; ++y)
        png_write_row(png, pixels + y * stride);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}

void writePngFile(const std::string& tmp,
                  const Image& image,
                  const std::optional<Rgb>& background,
                  int level) {
    // Over a background the image is opaque: an alpha channel would only say so.
    const int channels = background ? 3 : 4;
    const std::vector<std::uint8_t> pixels = toSrgb8(image, channels, background);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
        throw std::runtime_error(std::strerror(errno));
    PngErrorState error;
    if (!writePngRows(f, static_cast<png_uint_32>(image.width),
                      static_cast<png_uint_32>(image.height), channels, pixels.data(), level,
                      &error)) {
        std::fclose(f);
        throw std::runtime_error(std::string("libpng: ") + error.message);
    }
    closeChecked(f);
}

void writePpmFile(const std::string& tmp,
                  const Image& image,
                  const std::optional<Rgb>& background) {
    const std::vector<std::uint8_t> pixels = toSrgb8(image, 3, background);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
        throw std::runtime_error(std::strerror(errno));
    const bool ok = std::fprintf(f, "P6\n%d %d\n255\n", image.width, image.height) > 0 &&
                    std::fwrite(pixels.data(), 1, pixels.size(), f) == pixels.size();
    if (!ok) {
        const int err = errno;
        std::fclose(f);
        throw std::runtime_error(std::strerror(err));
    }
    closeChecked(f);
}

}  // namespace

ExrCompression parseExrCompression(const std::string& name) {
    for (ExrCompression c : kAllCompressions) {
        if (name == exrCompressionName(c))
            return c;
    }
    MC_THROW(InputError, "--exr-compression '", name,
             "' is not known (accepted: ", exrCompressionNames(), ")");
}

const char* exrCompressionName(ExrCompression c) {
    switch (c) {
        case ExrCompression::None:
            return "none";
        case ExrCompression::Rle:
            return "rle";
        case ExrCompression::Zips:
            return "zips";
        case ExrCompression::Zip:
            return "zip";
        case ExrCompression::Piz:
            return "piz";
        case ExrCompression::Pxr24:
            return "pxr24";
        case ExrCompression::B44:
            return "b44";
        case ExrCompression::B44a:
            return "b44a";
        case ExrCompression::Dwaa:
            return "dwaa";
        case ExrCompression::Dwab:
            return "dwab";
    }
    return "zip";
}

std::string exrCompressionNames() {
    std::string out;
    for (ExrCompression c : kAllCompressions)
        out += (out.empty() ? "" : ", ") + std::string(exrCompressionName(c));
    return out;
}

void checkWritable(const std::string& path) {
    formatOf(path);
    checkTarget(path);
    // Prove that the folder takes a new file: create one exclusively and remove it again.
    const std::string probe = probePathFor(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0)
        throwCannotWrite(path, std::strerror(errno));
    ::close(fd);
    if (::unlink(probe.c_str()) != 0)
        throwCannotWrite(path, std::strerror(errno));
}

void writeImage(const std::string& path, const Image& image, ExrPixelType exrType) {
    WriteOptions options;
    options.exrType = exrType;
    writeImage(path, image, options);
}

namespace {
void checkImage(const Image& image, const WriteOptions& options) {
    MC_CHECK(image.width > 0 && image.height > 0);
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    MC_CHECK(image.rgba.size() == 4 * n);
    MC_CHECK(image.depth.empty() || image.depth.size() == n);
    if (options.zipLevel < 0 || options.zipLevel > 9)
        MC_THROW(InputError, "compression level ", options.zipLevel, " is not 0 to 9");
}

// Writes `path`'s format into `tmp`; IoError naming `path` on failure.
void writeFormat(const std::string& path,
                 const std::string& tmp,
                 const Image& image,
                 const WriteOptions& options) {
    try {
        switch (formatOf(path)) {
            case Format::Exr:
                writeExrFile(tmp, image, options);
                break;
            case Format::Png:
                writePngFile(tmp, image, options.background, options.zipLevel);
                break;
            case Format::Ppm:
                writePpmFile(tmp, image, options.background);
                break;
        }
    } catch (const std::exception& e) {
        throwCannotWrite(path, e.what());
    }
}
}  // namespace

void writeImage(const std::string& path, const Image& image, const WriteOptions& options) {
    checkImage(image, options);
    formatOf(path);
    checkTarget(path);
    writeAtomically(path, [&](const std::string& tmp) { writeFormat(path, tmp, image, options); });
}

void writeImages(const std::vector<std::string>& paths,
                 const Image& image,
                 const WriteOptions& options) {
    checkImage(image, options);
    for (const std::string& path : paths) {
        formatOf(path);
        checkTarget(path);
    }
    static std::atomic<unsigned> counter{0};
    std::vector<std::string> temps;
    temps.reserve(paths.size());
    for (const std::string& path : paths)
        temps.push_back(detail::concat(path, ".tmp-", ::getpid(), "-", counter.fetch_add(1)));
    auto removeTemps = [&] {
        for (const std::string& t : temps)
            std::remove(t.c_str());
    };
    // Each file on its own thread (EXR's blocks also on OpenEXR's), then the renames only once
    // every file is complete.
    std::vector<std::exception_ptr> errors(paths.size());
    std::vector<std::thread> threads;
    for (std::size_t k = 1; k < paths.size(); ++k) {
        threads.emplace_back([&, k] {
            try {
                writeFormat(paths[k], temps[k], image, options);
            } catch (...) {
                errors[k] = std::current_exception();
            }
        });
    }
    if (!paths.empty()) {
        try {
            writeFormat(paths[0], temps[0], image, options);
        } catch (...) {
            errors[0] = std::current_exception();
        }
    }
    for (std::thread& t : threads)
        t.join();
    for (const std::exception_ptr& e : errors) {
        if (e) {
            removeTemps();
            std::rethrow_exception(e);
        }
    }
    for (std::size_t k = 0; k < paths.size(); ++k) {
        if (std::rename(temps[k].c_str(), paths[k].c_str()) != 0) {
            const int err = errno;
            removeTemps();
            throwCannotWrite(paths[k], std::strerror(err));
        }
    }
}

Image readExr(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        MC_THROW(InputError, "cannot open '", path,
                 "': ", fs::exists(path, ec) ? "not a regular file" : "no such file");
    }
    useExrThreads();
    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        const Imath::Box2i dw = header.dataWindow();
        Image image;
        image.width = dw.max.x - dw.min.x + 1;
        image.height = dw.max.y - dw.min.y + 1;
        if (image.width <= 0 || image.height <= 0) {
            MC_THROW(InputError, "'", path, "' has an empty data window");
        }
        const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
        image.rgba.assign(4 * n, 0.0f);
        const bool hasDepth = header.channels().findChannel("Z") != nullptr;
        if (hasDepth)
            image.depth.assign(n, 0.0f);

        // Slices are addressed relative to the data window's origin.
        const std::ptrdiff_t origin =
            static_cast<std::ptrdiff_t>(dw.min.y) * image.width + dw.min.x;
        Imf::FrameBuffer fb;
        const std::size_t xs = 4 * sizeof(float);
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4; ++c) {
            char* base = reinterpret_cast<char*>(image.rgba.data() + c) -
                         origin * static_cast<std::ptrdiff_t>(xs);
            // A missing alpha channel reads as opaque, missing colour as 0.
            fb.insert(names[c],
                      Imf::Slice(Imf::FLOAT, base, xs, xs * image.width, 1, 1, c == 3 ? 1.0 : 0.0));
        }
        if (hasDepth) {
            char* zbase = reinterpret_cast<char*>(image.depth.data()) -
                          origin * static_cast<std::ptrdiff_t>(sizeof(float));
            fb.insert("Z",
                      Imf::Slice(Imf::FLOAT, zbase, sizeof(float), sizeof(float) * image.width));
        }
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);

        for (auto it = header.begin(); it != header.end(); ++it) {
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                image.attributes[it.name()] = s->value();
            }
        }
        return image;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        MC_THROW(InputError, "'", path, "' is not a readable EXR file: ", e.what());
    }
}

}  // namespace vdbmarch::io
