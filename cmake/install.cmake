# Install rules and the Debian package (cpack -G DEB). Layout under the prefix:
#   bin/                                lauv-hil, lauv-onboard-demo, lauv-onboard-serial, lauv-candump-decode,
#                                       and tools/'s scripts as lauv-hil-with-vcan, lauv-hil-plot-mission,
#                                       lauv-hil-jitter-baseline, lauv-hil-rt-report
#   libexec/lauv-hil/lauv-rt-probe      the measuring side of lauv-hil-rt-report
#   share/lauv-hil/config/              vehicle configs, scenarios/, dune-lauv-hil.ini
#   share/lauv-hil/can-defs/lauv.dbc    the bus
#   share/lauv-hil/magnetic/            the World Magnetic Model as GeographicLib reads it (made by the build)
#   share/man/man1/PROGRAM.1.gz and share/bash-completion/completions/PROGRAM for every program in bin/,
#   share/doc/lauv-hil/{copyright,changelog.gz,README.md}, lib/systemd/system/lauv-hil@.service
# The binaries find share/lauv-hil from their own folder (bin/../share/lauv-hil: bridge/config/data_paths.h),
# so any prefix works: `cmake --install build --prefix DIR`, the package's /usr.
include(GNUInstallDirs)
# Installing and packaging copy what the build made and never build: cpack -G DEB (and its test)
# take seconds, not a build of the whole suite. Build first (tools/build).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(LAUV_DATA_DESTINATION ${CMAKE_INSTALL_DATADIR}/lauv-hil)

# Who answers for the package: its Maintainer, the copyright file's contact and the changelog's signature.
set(LAUV_PACKAGE_MAINTAINER "lauv-hil maintainers <maintainers@lauv-hil.example.org>" CACHE STRING
  "Maintainer of the Debian package, as \"Name <address>\"")

install(TARGETS lauv-hil lauv-onboard-demo lauv-onboard-serial lauv-candump-decode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The tools the README and the error messages name, with the package's prefix on PATH; each finds
# the installed lauv-hil and data from its own folder (and the tree's from tools/).
set(LAUV_INSTALLED_TOOLS with-vcan plot-mission jitter-baseline rt-report)
foreach(tool ${LAUV_INSTALLED_TOOLS})
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/${tool} DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME lauv-hil-${tool})
endforeach()
install(TARGETS lauv-rt-probe RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/lauv-hil)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${LAUV_DATA_DESTINATION}/config
  PATTERN magnetic EXCLUDE)  # NOAA's source coefficients; the converted model goes to magnetic/
install(FILES ${PROJECT_SOURCE_DIR}/can-defs/lauv.dbc DESTINATION ${LAUV_DATA_DESTINATION}/can-defs)
# The live view's page (run --web); Chart.js comes from Debian's libjs-chart.js.
install(FILES ${PROJECT_SOURCE_DIR}/bridge/web/page/index.html ${PROJECT_SOURCE_DIR}/bridge/web/page/app.js
  ${PROJECT_SOURCE_DIR}/bridge/web/page/style.css DESTINATION ${LAUV_DATA_DESTINATION}/web)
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
set(LAUV_OTHER_PROGRAMS lauv-onboard-demo lauv-onboard-serial lauv-candump-decode)
foreach(tool ${LAUV_INSTALLED_TOOLS})
  list(APPEND LAUV_OTHER_PROGRAMS lauv-hil-${tool})
endforeach()
foreach(program ${LAUV_OTHER_PROGRAMS})
  set(page ${PROJECT_BINARY_DIR}/share/man/${program}.1)
  configure_file(${PROJECT_SOURCE_DIR}/packaging/${program}.1.in ${page} @ONLY)
  add_custom_command(OUTPUT ${page}.gz COMMAND gzip -9 -n -c ${page} > ${page}.gz DEPENDS ${page}
    COMMENT "Compressing ${program}.1")
  add_custom_target(${program}_man_page ALL DEPENDS ${page}.gz)
  install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endforeach()
# One completion file for all programs, under each program's name (bash-completion loads
# completions/NAME when NAME is first completed).
foreach(program lauv-hil ${LAUV_OTHER_PROGRAMS})
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/lauv-hil.bash-completion
    DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME ${program})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/packaging/lauv-hil@.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/lauv-hil)
# Debian's copyright file (DEP-5: the project's Apache-2.0, the WMM's public domain) and the
# changelog of a native package, compressed without a timestamp.
set(LAUV_DOC_DIR ${PROJECT_BINARY_DIR}/share/doc)
configure_file(${PROJECT_SOURCE_DIR}/packaging/copyright.in ${LAUV_DOC_DIR}/copyright @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/packaging/changelog.in ${LAUV_DOC_DIR}/changelog @ONLY)
add_custom_command(OUTPUT ${LAUV_DOC_DIR}/changelog.gz
  COMMAND gzip -9 -n -c ${LAUV_DOC_DIR}/changelog > ${LAUV_DOC_DIR}/changelog.gz
  DEPENDS ${LAUV_DOC_DIR}/changelog
  COMMENT "Compressing the changelog")
add_custom_target(lauv_changelog ALL DEPENDS ${LAUV_DOC_DIR}/changelog.gz)
install(FILES ${LAUV_DOC_DIR}/copyright ${LAUV_DOC_DIR}/changelog.gz DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/lauv-hil)
# The control socket's Python client, where Debian's python3 finds it (PREFIX/lib/python3/dist-packages).
install(FILES ${PROJECT_SOURCE_DIR}/tools/python/lauv_hil_ctl.py DESTINATION lib/python3/dist-packages)

# cpack -G DEB (in the build folder): lauv-hil_VERSION_ARCH.deb. The library dependencies come from
# dpkg-shlibdeps on the binaries (libode8, libyaml-cpp0.7, libgeographiclib23, libfmt9, libccd2, libc6, ...).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lauv-hil)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "lauv-hil")
set(CPACK_PACKAGE_CONTACT "${LAUV_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "hardware-in-the-loop bridge for the LAUV autonomous underwater vehicle")
# (lines of at most 80 characters: Debian policy 3.4.1)
set(CPACK_PACKAGE_DESCRIPTION "A daemon that runs the LAUV's 6-DOF physics and is the vehicle's hardware
on SocketCAN and serial lines (CAN device twins and the six serial devices of
the real LAUV), with fault injection, a live control socket and timing-jitter
analysis; the on-board demo controllers, a candump decoder and the tools around
them (vcan in User-Mode Linux, mission plots, real-time measurements).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# iproute2: the daemon reads the CAN interface's bitrate and state with `ip`; lauv-hil-with-vcan makes vcans.
# python3: the control client module (lauv_hil_ctl) in dist-packages.
# libjs-chart.js: the live view's charts (run --web serves /usr/share/javascript/chart.js/chart.min.js).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "iproute2, python3, libjs-chart.js")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils")
# gnuplot-nox: --png and lauv-hil-plot-mission; rt-tests, jq, bsdextrautils: lauv-hil-jitter-baseline and
# lauv-hil-rt-report; user-mode-linux, kmod: lauv-hil-with-vcan on a kernel without vcan.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gnuplot-nox, rt-tests, jq, bsdextrautils, user-mode-linux, kmod")
include(CPack)
