# Install rules and the Debian package (cpack -G DEB). Layout under the prefix:
#   bin/                                lauv-hil, lauv-onboard-demo, lauv-onboard-serial, lauv-candump-decode
#   share/lauv-hil/config/              vehicle configs, scenarios/, dune-lauv-hil.ini
#   share/lauv-hil/can-defs/lauv.dbc    the bus
#   share/lauv-hil/magnetic/            the World Magnetic Model as GeographicLib reads it (made by the build)
#   share/man/man1/lauv-hil.1.gz, share/bash-completion/completions/lauv-hil, lib/systemd/system/lauv-hil@.service
# The binaries find share/lauv-hil from their own folder (bin/../share/lauv-hil: bridge/config/data_paths.h),
# so any prefix works: `cmake --install build --prefix DIR`, the package's /usr.
include(GNUInstallDirs)
# Installing and packaging copy what the build made and never build: cpack -G DEB (and its test)
# take seconds, not a build of the whole suite. Build first (tools/build).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(LAUV_DATA_DESTINATION ${CMAKE_INSTALL_DATADIR}/lauv-hil)

install(TARGETS lauv-hil lauv-onboard-demo lauv-onboard-serial lauv-candump-decode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${LAUV_DATA_DESTINATION}/config
  PATTERN magnetic EXCLUDE)  # NOAA's source coefficients; the converted model goes to magnetic/
install(FILES ${PROJECT_SOURCE_DIR}/can-defs/lauv.dbc DESTINATION ${LAUV_DATA_DESTINATION}/can-defs)
install(FILES ${PROJECT_BINARY_DIR}/share/magnetic/wmm2025.wmm ${PROJECT_BINARY_DIR}/share/magnetic/wmm2025.wmm.cof
  DESTINATION ${LAUV_DATA_DESTINATION}/magnetic)

# The man page, compressed as Debian ships them (gzip -n: no timestamp, the same bytes every build).
# Its version line comes from project(VERSION) like every --version.
set(LAUV_MAN_PAGE ${PROJECT_BINARY_DIR}/share/man/lauv-hil.1)
set(LAUV_MAN_PAGE_GZ ${LAUV_MAN_PAGE}.gz)
configure_file(${PROJECT_SOURCE_DIR}/packaging/lauv-hil.1.in ${LAUV_MAN_PAGE} @ONLY)
add_custom_command(OUTPUT ${LAUV_MAN_PAGE_GZ}
  COMMAND gzip -9 -n -c ${LAUV_MAN_PAGE} > ${LAUV_MAN_PAGE_GZ}
  DEPENDS ${LAUV_MAN_PAGE}
  COMMENT "Compressing the man page")
add_custom_target(lauv_man_page ALL DEPENDS ${LAUV_MAN_PAGE_GZ})
install(FILES ${LAUV_MAN_PAGE_GZ} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
# The other installed programs' pages, the same way.
foreach(program lauv-onboard-demo lauv-onboard-serial lauv-candump-decode)
  set(page ${PROJECT_BINARY_DIR}/share/man/${program}.1)
  configure_file(${PROJECT_SOURCE_DIR}/packaging/${program}.1.in ${page} @ONLY)
  add_custom_command(OUTPUT ${page}.gz COMMAND gzip -9 -n -c ${page} > ${page}.gz DEPENDS ${page}
    COMMENT "Compressing ${program}.1")
  add_custom_target(${program}_man_page ALL DEPENDS ${page}.gz)
  install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/packaging/lauv-hil.bash-completion
  DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME lauv-hil)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/lauv-hil@.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/lauv-hil)
# The control socket's Python client, where Debian's python3 finds it (PREFIX/lib/python3/dist-packages).
install(FILES ${PROJECT_SOURCE_DIR}/tools/python/lauv_hil_ctl.py DESTINATION lib/python3/dist-packages)

# cpack -G DEB (in the build folder): lauv-hil_VERSION_ARCH.deb. The library dependencies come from
# dpkg-shlibdeps on the binaries (libode8, libyaml-cpp0.7, libgeographiclib23, libfmt9, libccd2, libc6, ...).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lauv-hil)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "lauv-hil")
set(CPACK_PACKAGE_CONTACT "lauv-hil maintainers <lauv-hil@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "hardware-in-the-loop bridge for the LAUV autonomous underwater vehicle")
set(CPACK_PACKAGE_DESCRIPTION "A daemon that runs the LAUV's 6-DOF physics and is the vehicle's hardware on SocketCAN and
serial lines (CAN device twins and the six serial devices of the real LAUV), with fault injection, a
live control socket and timing-jitter analysis; the on-board demo controllers and a candump decoder.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils, iproute2")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gnuplot-nox, rt-tests, user-mode-linux")
include(CPack)
