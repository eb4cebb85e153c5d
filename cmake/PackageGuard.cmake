# Read by cpack before it packages (CPACK_PROJECT_CONFIG_FILE).
if(CPACK_SPHSIM_NATIVE AND NOT CPACK_SPHSIM_PACKAGE_NATIVE)
  message(FATAL_ERROR
    "this build is compiled with -march=native (SPHSIM_NATIVE=ON): its package would stop with "
    "'illegal instruction' on CPUs without this one's instruction set. For a package for other "
    "machines reconfigure with -DSPHSIM_NATIVE=OFF and rebuild; to package this build for machines "
    "like this one anyway, run cpack -G DEB -D CPACK_SPHSIM_PACKAGE_NATIVE=ON")
endif()
if(CPACK_SPHSIM_NATIVE)
  set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
      "${CPACK_PACKAGE_DESCRIPTION}\nBuilt with -march=native: runs only on CPUs with the build machine's instruction set.")
endif()
