# The Debian package: `cpack -G DEB` in the build folder writes sphsim_<version>_<arch>.deb, which
# installs /usr/bin/sphsim and /usr/share/sphsim/. The libraries it links are found by
# dpkg-shlibdeps (package dpkg-dev); what the program loads or runs by name is declared here.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sphsim)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(SPHSIM_PACKAGE_MAINTAINER "sphsim developers <sphsim@localhost>" CACHE STRING
    "The package's Maintainer field: whoever builds and hands out the .deb")
set(CPACK_PACKAGE_CONTACT "${SPHSIM_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Interactive SPH fluid simulator controlled by Lua scene files")
set(CPACK_PACKAGE_DESCRIPTION
    "sphsim simulates fluids with smoothed-particle hydrodynamics in a window or headless\n(OSMesa): dam breaks, validation against measurements, a benchmark. Scenes are\nLua files, reloaded when saved; `sphsim scenes` lists the shipped ones.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# GLFW opens libGL.so.1 at run time (dlopen), which dpkg-shlibdeps cannot see.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgl1")
# --video and the window's recording pipe frames to ffmpeg (PNG files without it); xvfb gives the
# window a display on a machine without one.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ffmpeg")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "xvfb")
# A -march=native build runs only on CPUs like the build machine's: PackageGuard.cmake makes
# cpack refuse it unless asked with -D CPACK_SPHSIM_PACKAGE_NATIVE=ON.
set(CPACK_SPHSIM_NATIVE "${SPHSIM_NATIVE}")
set(CPACK_PROJECT_CONFIG_FILE "${CMAKE_CURRENT_LIST_DIR}/PackageGuard.cmake")
include(CPack)
