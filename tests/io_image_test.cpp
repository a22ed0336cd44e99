// Writing images: EXR round trips (float, half, depth, attributes), PNG and PPM contents,
// atomic writes that leave the target alone on failure, and checkWritable.
#include "base/errors.h"
#include "io/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <grp.h>
#include <iterator>
#include <png.h>
#include <pwd.h>
#include <string>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using vdbmarch::InputError;
using vdbmarch::IoError;
namespace io = vdbmarch::io;

class TempFolder {
  public:
    TempFolder() {
        static std::atomic<int> counter{0};
        path_ = fs::temp_directory_path() / ("vdbmarch_image_test_" + std::to_string(::getpid()) +
                                             "_" + std::to_string(counter++));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempFolder() {
        std::error_code ec;
        fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    /// Names of everything in the folder.
    std::vector<std::string> entries() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(path_))
            out.push_back(e.path().filename());
        std::sort(out.begin(), out.end());
        return out;
    }

  private:
    fs::path path_;
};

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
}

/// A w x h image whose every channel differs: colour below and above 1, alpha in [0,1].
io::Image testImage(int w, int h, bool depth) {
    io::Image img;
    img.width = w;
    img.height = h;
    img.rgba.resize(4 * static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            p[0] = 0.001f * x + 0.1f * y;
            p[1] = 1.0001f + 0.37f * x;  // not representable as a half
            p[2] = 3.25f * y - 0.5f;
            p[3] = static_cast<float>(x + y) / static_cast<float>(w + h);
        }
    }
    if (depth) {
        img.depth.resize(static_cast<size_t>(w) * h);
        for (size_t i = 0; i < img.depth.size(); ++i)
            img.depth[i] = 1.0001f + 7.5f * i;
    }
    img.attributes["vdbmarch/camera"] = "eye 0 0 5 look 0 0 0";
    img.attributes["vdbmarch/steps"] = "512";
    return img;
}

TEST(Image, ExrFloatRoundTripIsExact) {
    TempFolder tmp;
    const std::string path = tmp.file("out.exr");
    const io::Image img = testImage(5, 3, true);
    io::writeImage(path, img, io::ExrPixelType::Float);
    EXPECT_EQ(tmp.entries(), std::vector<std::string>{"out.exr"});  // no temporary file left

    const io::Image back = io::readExr(path);
    ASSERT_EQ(back.width, 5);
    ASSERT_EQ(back.height, 3);
    EXPECT_EQ(back.rgba, img.rgba);
    EXPECT_EQ(back.depth, img.depth);
    EXPECT_EQ(back.attributes.at("vdbmarch/camera"), "eye 0 0 5 look 0 0 0");
    EXPECT_EQ(back.attributes.at("vdbmarch/steps"), "512");
    // Top row first: pixel (0, 2) is the start of the last row.
    EXPECT_FLOAT_EQ(back.pixel(0, 2)[2], 3.25f * 2 - 0.5f);
}

TEST(Image, ExrHalfRoundTripRoundsColourButKeepsDepth) {
    TempFolder tmp;
    const std::string path = tmp.file("half.EXR");  // extensions are case-insensitive
    const io::Image img = testImage(4, 4, true);
    io::writeImage(path, img, io::ExrPixelType::Half);
    const io::Image back = io::readExr(path);
    ASSERT_EQ(back.rgba.size(), img.rgba.size());
    for (size_t i = 0; i < img.rgba.size(); ++i) {
        // A half has an 11-bit significand: relative error at most 2^-11.
        EXPECT_NEAR(back.rgba[i], img.rgba[i], std::abs(img.rgba[i]) * 4.9e-4 + 6e-8) << i;
    }
    EXPECT_EQ(back.pixel(0, 0)[1], 1.0f);  // 1.0001 has no half; the nearest is 1
    EXPECT_EQ(back.depth, img.depth);      // Z stays 32-bit float
    EXPECT_EQ(back.attributes.at("vdbmarch/steps"), "512");

    // Half data take fewer bytes than the same image as float.
    const std::string floatPath = tmp.file("float.exr");
    io::writeImage(floatPath, img, io::ExrPixelType::Float);
    EXPECT_LT(fs::file_size(path), fs::file_size(floatPath));
}

TEST(Image, ExrWithoutDepthHasNoZ) {
    TempFolder tmp;
    const std::string path = tmp.file("noz.exr");
    io::Image img = testImage(3, 2, false);
    img.attributes.clear();
    io::writeImage(path, img);
    const io::Image back = io::readExr(path);
    EXPECT_TRUE(back.depth.empty());
    EXPECT_EQ(back.rgba, img.rgba);
}

TEST(Image, PngHasTheRightSizeAndSrgbValues) {
    TempFolder tmp;
    const std::string path = tmp.file("preview.png");
    io::Image img;
    img.width = 7;
    img.height = 5;
    img.rgba.assign(4 * 7 * 5, 0.0f);
    float* p = img.pixel(6, 4);
    // Premultiplied by alpha 0.25; PNG stores straight alpha, so the colour is divided back.
    p[0] = 0.125f;  // straight 0.5: sRGB 0.7354 -> 188
    p[1] = 0.5f;    // straight 2.0: clamped -> 255
    p[2] = -0.25f;  // straight -1: clamped -> 0
    p[3] = 0.25f;   // alpha is linear -> 64
    float* q = img.pixel(1, 0);
    q[0] = 0.001f;  // linear segment: 12.92 * 0.001 * 255 = 3.3 -> 3
    q[1] = 0.2f;    // 1.055 * 0.2^(1/2.4) - 0.055 = 0.4845 -> 124
    q[2] = 1.0f;
    q[3] = 1.0f;
    io::writeImage(path, img);
    EXPECT_EQ(tmp.entries(), std::vector<std::string>{"preview.png"});

    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
    EXPECT_EQ(png.width, 7u);
    EXPECT_EQ(png.height, 5u);
    EXPECT_TRUE(png.format & PNG_FORMAT_FLAG_ALPHA);
    EXPECT_TRUE(png.format & PNG_FORMAT_FLAG_COLOR);
    EXPECT_FALSE(png.format & PNG_FORMAT_FLAG_LINEAR);  // 8-bit
    png.format = PNG_FORMAT_RGBA;
    std::vector<unsigned char> data(PNG_IMAGE_SIZE(png));
    ASSERT_TRUE(png_image_finish_read(&png, nullptr, data.data(), 0, nullptr)) << png.message;
    const unsigned char* a = &data[4 * (4 * 7 + 6)];
    EXPECT_EQ(a[0], 188);
    EXPECT_EQ(a[1], 255);
    EXPECT_EQ(a[2], 0);
    EXPECT_EQ(a[3], 64);
    const unsigned char* b = &data[4 * 1];
    EXPECT_EQ(b[0], 3);
    EXPECT_EQ(b[1], 124);
    EXPECT_EQ(b[2], 255);
    EXPECT_EQ(b[3], 255);
    EXPECT_EQ(data[0], 0);  // black, transparent
    EXPECT_EQ(data[3], 0);
}

TEST(Image, PpmIsP6WithSrgbColour) {
    TempFolder tmp;
    const std::string path = tmp.file("out.ppm");
    io::Image img;
    img.width = 4;
    img.height = 2;
    img.rgba.assign(4 * 4 * 2, 0.0f);
    img.pixel(3, 1)[0] = 1.0f;
    img.pixel(3, 1)[1] = 0.5f;
    img.pixel(3, 1)[3] = 0.1f;  // alpha is dropped
    io::writeImage(path, img);
    const std::string bytes = readBytes(path);
    const std::string header = "P6\n4 2\n255\n";
    ASSERT_EQ(bytes.size(), header.size() + 4 * 2 * 3);
    EXPECT_EQ(bytes.substr(0, header.size()), header);
    const std::string last = bytes.substr(bytes.size() - 3);
    EXPECT_EQ(static_cast<unsigned char>(last[0]), 255);
    EXPECT_EQ(static_cast<unsigned char>(last[1]), 188);
    EXPECT_EQ(static_cast<unsigned char>(last[2]), 0);
}

// The 8-bit sRGB code of a linear value, computed here in double precision.
int srgbByte(double linear) {
    const double c = std::clamp(linear, 0.0, 1.0);
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return static_cast<int>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
}

// Empty, partly covered, opaque and over-bright pixels (premultiplied colour, alpha).
io::Image backgroundTestImage() {
    io::Image img;
    img.width = 5;
    img.height = 1;
    img.rgba = {
        0.0f, 0.0f,  0.0f, 0.0f,   // empty
        0.3f, 0.05f, 0.1f, 0.5f,   // half covered
        0.1f, 0.2f,  0.0f, 0.25f,  // a quarter
        0.7f, 0.01f, 0.4f, 1.0f,   // opaque
        0.9f, 0.9f,  0.2f, 0.6f,   // green above 1: clamps
    };
    return img;
}

const io::Rgb kBackground{0.2f, 0.5f, 0.9f};

// C + (1 - a) B of pixel x, as 8-bit sRGB.
int expectedOver(const io::Image& img, int x, int c) {
    const float* p = img.pixel(x, 0);
    return srgbByte(static_cast<double>(p[c]) + (1.0 - p[3]) * kBackground[c]);
}

TEST(Image, PngOverABackgroundIsOpaqueColourPlusOneMinusAlphaTimesBackground) {
    TempFolder tmp;
    const std::string path = tmp.file("over.png");
    const io::Image img = backgroundTestImage();
    io::WriteOptions options;
    options.background = kBackground;
    io::writeImage(path, img, options);

    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
    EXPECT_EQ(png.width, 5u);
    EXPECT_EQ(png.height, 1u);
    EXPECT_FALSE(png.format & PNG_FORMAT_FLAG_ALPHA) << "opaque over a background";
    EXPECT_TRUE(png.format & PNG_FORMAT_FLAG_COLOR);
    png.format = PNG_FORMAT_RGB;
    std::vector<unsigned char> data(PNG_IMAGE_SIZE(png));
    ASSERT_TRUE(png_image_finish_read(&png, nullptr, data.data(), 0, nullptr)) << png.message;
    // The empty pixel is the background itself: linear 0.2, 0.5, 0.9 in sRGB.
    EXPECT_EQ(data[0], 124);
    EXPECT_EQ(data[1], 188);
    EXPECT_EQ(data[2], 243);
    for (int x = 0; x < 5; ++x) {
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(data[3 * x + c], expectedOver(img, x, c))
                << "pixel " << x << " channel " << c;
    }
    // Opaque: the colour alone, whatever the background.
    EXPECT_EQ(data[9], srgbByte(0.7));

    // Without a background the same image keeps its alpha.
    const std::string straight = tmp.file("straight.png");
    io::writeImage(straight, img);
    png_image again;
    std::memset(&again, 0, sizeof(again));
    again.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_file(&again, straight.c_str())) << again.message;
    EXPECT_TRUE(again.format & PNG_FORMAT_FLAG_ALPHA);
    png_image_free(&again);
}

TEST(Image, PpmOverABackgroundIsColourPlusOneMinusAlphaTimesBackground) {
    TempFolder tmp;
    const std::string path = tmp.file("over.ppm");
    const io::Image img = backgroundTestImage();
    io::WriteOptions options;
    options.background = kBackground;
    io::writeImage(path, img, options);
    const std::string bytes = readBytes(path);
    const std::string header = "P6\n5 1\n255\n";
    ASSERT_EQ(bytes.size(), header.size() + 5 * 3);
    EXPECT_EQ(bytes.substr(0, header.size()), header);
    for (int x = 0; x < 5; ++x) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(static_cast<unsigned char>(bytes[header.size() + 3 * x + c]),
                      expectedOver(img, x, c))
                << "pixel " << x << " channel " << c;
        }
    }
}

TEST(Image, ExrIgnoresTheBackground) {
    TempFolder tmp;
    const io::Image img = testImage(6, 4, true);
    io::WriteOptions options;
    options.background = kBackground;
    io::writeImage(tmp.file("with.exr"), img, options);
    io::writeImage(tmp.file("without.exr"), img);
    EXPECT_EQ(readBytes(tmp.file("with.exr")), readBytes(tmp.file("without.exr")));
    const io::Image back = io::readExr(tmp.file("with.exr"));
    EXPECT_EQ(back.rgba, img.rgba);  // alpha and colour as rendered
}

TEST(Image, WriteUnderARegularFileIsIoError) {
    TempFolder tmp;
    writeBytes(tmp.file("plain"), "a regular file");
    const std::string path = tmp.file("plain/out.exr");
    EXPECT_THROW(io::writeImage(path, testImage(2, 2, false)), IoError);
    EXPECT_THROW(io::checkWritable(path), IoError);
    EXPECT_EQ(readBytes(tmp.file("plain")), "a regular file");
    EXPECT_EQ(tmp.entries(), std::vector<std::string>{"plain"});
}

TEST(Image, FailedWriteLeavesTheTargetUnchanged) {
    TempFolder tmp;
    const std::string path = tmp.file("keep.exr");
    writeBytes(path, "the previous render");
    // "channels" is a reserved EXR header attribute of another type: OpenEXR refuses it after
    // the temporary file has been opened.
    io::Image img = testImage(3, 3, true);
    img.attributes["channels"] = "not a channel list";
    try {
        io::writeImage(path, img);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cannot write '" + path + "': ", 0), 0u) << e.what();
    }
    EXPECT_EQ(readBytes(path), "the previous render");
    EXPECT_EQ(tmp.entries(), std::vector<std::string>{"keep.exr"});
}

// The checks of FolderWithoutWritePermissionIsIoError in `folder` (which the current user
// owns): "" when they all hold, else what failed, one line each.
std::string unwritableFolderChecks(const fs::path& folder) {
    std::string failed;
    try {
        const fs::path ro = folder / "ro";
        const std::string target = (ro / "keep.png").string();
        fs::create_directories(ro);
        writeBytes(target, "old");
        fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
        try {
            io::checkWritable(target);
            failed += "checkWritable did not throw IoError\n";
        } catch (const IoError&) {
        }
        try {
            io::writeImage(target, testImage(2, 2, false));
            failed += "writeImage did not throw IoError\n";
        } catch (const IoError&) {
        }
        fs::permissions(ro, fs::perms::owner_all);
        if (readBytes(target) != "old")
            failed += "the existing file changed\n";
    } catch (const std::exception& e) {
        failed += std::string("unexpected exception: ") + e.what() + "\n";
    }
    return failed;
}

// Runs unwritableFolderChecks as the unprivileged user `nobody`, in a child process that gives
// up root as `setpriv --reuid --regid --clear-groups` would (permissions do not stop root).
// Returns what failed, or why the checks could not run.
std::string unwritableFolderChecksUnprivileged(const fs::path& folder) {
    uid_t uid = 65534;
    gid_t gid = 65534;
    if (const passwd* pw = ::getpwnam("nobody")) {
        uid = pw->pw_uid;
        gid = pw->pw_gid;
    }
    if (::chown(folder.c_str(), uid, gid) != 0)
        return "cannot give " + folder.string() + " to user nobody: " + std::strerror(errno);
    int fds[2];
    if (::pipe(fds) != 0)
        return std::string("pipe: ") + std::strerror(errno);
    const pid_t child = ::fork();
    if (child < 0)
        return std::string("fork: ") + std::strerror(errno);
    if (child == 0) {
        ::close(fds[0]);
        std::string out;
        if (::setgroups(0, nullptr) != 0 || ::setresgid(gid, gid, gid) != 0 ||
            ::setresuid(uid, uid, uid) != 0) {
            out = std::string("cannot become user nobody: ") + std::strerror(errno) + "\n";
        } else if (::geteuid() == 0 || ::setresuid(0, 0, 0) == 0) {
            out = "still root after giving it up\n";
        } else {
            out = unwritableFolderChecks(folder);
        }
        const ssize_t written = ::write(fds[1], out.data(), out.size());
        ::_exit(written == static_cast<ssize_t>(out.size()) ? 0 : 1);
    }
    ::close(fds[1]);
    std::string out;
    char buf[512];
    ssize_t n;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0)
        out.append(buf, static_cast<std::size_t>(n));
    ::close(fds[0]);
    int status = 0;
    if (::waitpid(child, &status, 0) != child || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        out += "the unprivileged child did not exit cleanly\n";
    return out;
}

TEST(Image, FolderWithoutWritePermissionIsIoError) {
    TempFolder tmp;
    // As root the checks run as user nobody: root writes to a read-only folder, so the test
    // would check nothing. Either way it runs; it never skips.
    const bool root = ::geteuid() == 0;
    const std::string failed =
        root ? unwritableFolderChecksUnprivileged(tmp.path()) : unwritableFolderChecks(tmp.path());
    EXPECT_EQ(failed, "") << (root ? "as user nobody" : "as this user");
}

TEST(Image, TargetThatIsAFolderIsIoError) {
    TempFolder tmp;
    const std::string path = tmp.file("dir.png");
    fs::create_directories(path);
    EXPECT_THROW(io::checkWritable(path), IoError);
    EXPECT_THROW(io::writeImage(path, testImage(2, 2, false)), IoError);
    EXPECT_TRUE(fs::is_directory(path));
}

TEST(Image, CheckWritableAcceptsKnownFormatsAndLeavesNothing) {
    TempFolder tmp;
    for (const char* name : {"a.exr", "b.PNG", "c.ppm", "d.Exr"}) {
        EXPECT_NO_THROW(io::checkWritable(tmp.file(name))) << name;
    }
    EXPECT_TRUE(tmp.entries().empty());

    // A relative path without a folder part is checked in the working folder.
    const fs::path cwd = fs::current_path();
    fs::current_path(tmp.path());
    EXPECT_NO_THROW(io::checkWritable("here.exr"));
    fs::current_path(cwd);
    EXPECT_TRUE(tmp.entries().empty());
}

TEST(Image, CheckWritableRejectsUnknownExtensions) {
    TempFolder tmp;
    const std::string path = tmp.file("out.jpg");
    try {
        io::checkWritable(path);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "unknown image format '.jpg' for '" + path + "' (use .exr, .png or .ppm)");
    }
    EXPECT_THROW(io::checkWritable(tmp.file("noext")), InputError);
    EXPECT_THROW(io::writeImage(tmp.file("out.tiff"), testImage(2, 2, false)), InputError);
    EXPECT_TRUE(tmp.entries().empty());
}

TEST(Image, CheckWritableRejectsMissingFolders) {
    TempFolder tmp;
    const std::string path = tmp.file("missing/sub/out.exr");
    try {
        io::checkWritable(path);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot write '" + path + "': " + std::strerror(ENOENT));
    }
    EXPECT_THROW(io::writeImage(path, testImage(2, 2, false)), IoError);
    EXPECT_FALSE(fs::exists(tmp.file("missing")));
}

TEST(Image, ReadExrOfMissingOrForeignFileIsInputError) {
    TempFolder tmp;
    EXPECT_THROW(io::readExr(tmp.file("none.exr")), InputError);
    writeBytes(tmp.file("text.exr"), "not an exr file");
    EXPECT_THROW(io::readExr(tmp.file("text.exr")), InputError);
}

}  // namespace
