# Install-time part of systemd/CMakeLists.txt (run by cmake --install and by cpack), with
# FIELDTRACK_SOURCE_DIR, FIELDTRACK_STAGING_DIR and FIELDTRACK_BINDIR set by the install(CODE) before it.
#
# The config lives where the unit's ExecStart and ConfigurationDirectory= say, /etc/fieldtrack, for a
# system prefix (/usr: the .deb; /usr/local: cmake --install's default). Any other prefix keeps it
# under the prefix (<prefix>/etc/fieldtrack), so a trial install never writes to the host's /etc.
# DESTDIR is honoured throughout (file(INSTALL) adds it).

if(CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  set(config_dir "/etc/fieldtrack")
else()
  set(config_dir "${CMAKE_INSTALL_PREFIX}/etc/fieldtrack")
endif()
set(daemon_path "${CMAKE_INSTALL_PREFIX}/${FIELDTRACK_BINDIR}/fieldtrackd")

# The unit: the source says /usr/bin/fieldtrackd and /etc/fieldtrack (the .deb's layout).
file(READ "${FIELDTRACK_SOURCE_DIR}/fieldtrackd.service" unit)
string(REPLACE "ExecStart=/usr/bin/fieldtrackd --config /etc/fieldtrack/fieldtrackd.json"
               "ExecStart=${daemon_path} --config ${config_dir}/fieldtrackd.json" unit "${unit}")
string(FIND "${unit}" "ExecStart=${daemon_path} --config ${config_dir}/fieldtrackd.json" found)
if(found EQUAL -1)
  message(FATAL_ERROR "fieldtrack install: fieldtrackd.service has no line "
                      "'ExecStart=/usr/bin/fieldtrackd --config /etc/fieldtrack/fieldtrackd.json' to adapt")
endif()
file(WRITE "${FIELDTRACK_STAGING_DIR}/fieldtrackd.service" "${unit}")
file(INSTALL "${FIELDTRACK_STAGING_DIR}/fieldtrackd.service"
     DESTINATION "${CMAKE_INSTALL_PREFIX}/lib/systemd/system" FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

# The config: an existing file (the administrator's, changed or not) is kept; the default is also in
# share/doc/fieldtrack/examples/fieldtrackd.json to compare with.
set(config_file "$ENV{DESTDIR}${config_dir}/fieldtrackd.json")
if(EXISTS "${config_file}")
  message(STATUS "Keeping: ${config_file} (exists; the default is share/doc/fieldtrack/examples/fieldtrackd.json)")
else()
  file(INSTALL "${FIELDTRACK_SOURCE_DIR}/fieldtrackd.json" DESTINATION "${config_dir}"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endif()
