// The viewer's page (viewer/page/), embedded into the binary at build time
// (cmake/EmbedPage.cmake): the server reads no file to serve it and the page loads nothing
// from elsewhere.
#pragma once

#include <cstddef>

namespace vdbmarch::viewer {

struct PageFile {
    const char* path;  ///< relative to viewer/page, e.g. "index.html"
    const char* text;
};
extern const PageFile kPageFiles[];
extern const std::size_t kPageFileCount;

}  // namespace vdbmarch::viewer
