# Install layout and the Debian package: binaries, the systemd unit, the sysusers.d user, the default
# config (never overwriting a changed one), docs, and CPack's DEB generator with its maintainer scripts.
#   cmake --install BUILD [--prefix /usr]      # a system install
#   cd BUILD && cpack -G DEB                     # fieldtrack_<version>_<arch>.deb
# tools/check-package.sh checks the unit, the package's install and removal, and the daemon it starts.
include(GNUInstallDirs)

# Added from the root after daemon/ and tools/, so the targets exist by now.
foreach(program fieldtrackd fieldtrack fieldtrack-sim)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  else()
    message(STATUS "fieldtrack install: no target ${program} yet; it is not installed or packaged")
  endif()
endforeach()

# The unit and the config are placed at install time (install_config.cmake): the unit's ExecStart
# names the binary under the prefix given then (cpack installs with /usr; `cmake --install --prefix`
# may choose another), and the config is left alone when a file is already there.
install(CODE "set(FIELDTRACK_SOURCE_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")
set(FIELDTRACK_STAGING_DIR \"${CMAKE_CURRENT_BINARY_DIR}/staging\")
set(FIELDTRACK_BINDIR \"${CMAKE_INSTALL_BINDIR}\")")
install(SCRIPT install_config.cmake)

install(FILES fieldtrack.sysusers.conf DESTINATION lib/sysusers.d RENAME fieldtrack.conf)

# Docs, and examples that are not active as installed: the udev rule needs the adapter's own
# vendor/product/serial (it says how to find them), so it cannot be a working rule in lib/udev/rules.d.
set(doc_dir ${CMAKE_INSTALL_DATADIR}/doc/fieldtrack)
file(GLOB doc_pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${doc_pages} DESTINATION ${doc_dir})
file(GLOB doc_examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/examples/*.json)
install(FILES ${doc_examples} 99-fieldtrack-turntable.rules fieldtrackd.json DESTINATION ${doc_dir}/examples)

# Man pages, written in docs/man/ (roff): installed gzipped with -9n as Debian policy wants (no name
# or time stamp in the header, so the package is reproducible), which cpack's DEB generator does not
# do. They are compressed at build time, by the default target.
find_program(FIELDTRACK_GZIP gzip REQUIRED)
set(man_pages fieldtrackd.8 fieldtrack.1 fieldtrack-sim.1 fieldtrackd.json.5)
set(compressed)
foreach(page ${man_pages})
  string(REGEX REPLACE ".*\\.([1-8])$" "\\1" section ${page})
  set(source ${PROJECT_SOURCE_DIR}/docs/man/${page})
  set(output ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.gz)
  add_custom_command(OUTPUT ${output} DEPENDS ${source}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
                     COMMAND sh -c "\"$1\" -9n -c \"$2\" > \"$3\"" sh ${FIELDTRACK_GZIP} ${source} ${output}
                     COMMENT "gzip -9n ${page}" VERBATIM)
  install(FILES ${output} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  list(APPEND compressed ${output})
endforeach()
# The Debian changelog, compressed the same way, and the copyright file (DEP-5), where Debian
# policy puts them: /usr/share/doc/PACKAGE/{changelog.Debian.gz,copyright}.
set(changelog ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz)
add_custom_command(OUTPUT ${changelog} DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog
                   COMMAND sh -c "\"$1\" -9n -c \"$2\" > \"$3\"" sh ${FIELDTRACK_GZIP}
                           ${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog ${changelog}
                   COMMENT "gzip -9n changelog.Debian" VERBATIM)
install(FILES ${changelog} debian/copyright DESTINATION ${doc_dir})
add_custom_target(fieldtrack_package_docs ALL DEPENDS ${compressed} ${changelog})

# Bash completion of the fieldtrack CLI's verbs and options, where bash-completion looks for it.
install(FILES ${PROJECT_SOURCE_DIR}/tools/cli/fieldtrack.bash-completion
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME fieldtrack)

# The Debian package. Library dependencies come from dpkg-shlibdeps (dpkg-dev, tools/setup.sh); the
# rest are the tools the maintainer scripts call.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fieldtrack)
set(CPACK_PACKAGE_VERSION ${CMAKE_PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${CMAKE_PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "fieldtrackd reads a two-axis turntable's encoders over a serial port,
calibrates the turntable's position and heading in a runway's field frame from sightings of
control points, and turns the camera-frame target poses a vision process sends over UDP into
field-frame tracks. Includes the operator's command line (fieldtrack) and a turntable simulator.")
set(CPACK_PACKAGE_CONTACT "fieldtrack maintainers <fieldtrack@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers, init-system-helpers (>= 1.54)")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
