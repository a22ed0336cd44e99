# mc_viewer: `vdbmarch view`, an HTTP server (Debian's cpp-httplib) with one embedded page that
# renders a volume interactively on one Renderer.
find_package(PkgConfig REQUIRED)
# GLOBAL: the tests talk to the viewer with the library's client.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The page's files, embedded under their paths relative to viewer/page.
file(GLOB MC_VIEWER_PAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
set(MC_VIEWER_PAGE_CPP ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
include(EmbedPage)
mc_embed_page(OUTPUT ${MC_VIEWER_PAGE_CPP} BASE ${CMAKE_CURRENT_SOURCE_DIR}/page
    FILES ${MC_VIEWER_PAGE})

add_library(mc_viewer STATIC params.cpp frame_queue.cpp png_encode.cpp server.cpp
    ${MC_VIEWER_PAGE_CPP})
target_include_directories(mc_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_viewer PUBLIC mc_render mc_io Threads::Threads
    PRIVATE PkgConfig::HTTPLIB PNG::PNG nlohmann_json::nlohmann_json mc_warnings mc_sanitizers)
