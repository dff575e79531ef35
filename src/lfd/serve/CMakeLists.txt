# The viewer's page (web/), embedded so that `lfd serve` reads nothing from outside its work
# folder and fetches nothing at run time.
file(GLOB LFD_WEB_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/web/*.html ${CMAKE_SOURCE_DIR}/web/*.js ${CMAKE_SOURCE_DIR}/web/*.css)
lfd_embed_files(${CMAKE_BINARY_DIR}/src/lfd/serve/web_assets_data.h kWebAssets NAME ${LFD_WEB_FILES})

# Debian builds cpp-httplib as a library (libcpp-httplib-dev: no CMake package, a .so and a
# pkg-config file). Its Cflags matter: the .so is built with OpenSSL, zlib and Brotli support,
# which change the layout of httplib's classes, so every file that includes httplib.h must see
# the same CPPHTTPLIB_* macros (PkgConfig::HTTPLIB carries them) or it corrupts memory.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The request parameters' parser on its own (no HTTP library): the fuzz targets link it.
lfd_add_library(serve_parameters
  SOURCES request_parameters.cc
  DEPS lfd_util)

lfd_add_library(serve
  SOURCES viewer_server.cc viewer_job.cc web_assets.cc http_server.cc
  DEPS lfd_serve_parameters lfd_emulate lfd_transmit lfd_retarget lfd_lightfield lfd_capture lfd_scene lfd_display lfd_util nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)

lfd_add_test(serve serve_test
  SOURCES viewer_server_test.cc
  DEPS lfd_serve)
