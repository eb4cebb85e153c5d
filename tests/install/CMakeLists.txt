# The installed program and the Debian package, as a user gets them.
add_test(NAME "install: the moved prefix runs from anywhere without the source tree"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
add_test(NAME "install: cpack -G DEB holds the program, its data and its Depends"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION} ${SPHSIM_NATIVE})
