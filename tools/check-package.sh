#!/usr/bin/env bash
# Checks the systemd unit and the Debian package of an already built tree:
#   tools/check-package.sh BUILD_DIR
# 1. systemd-analyze security (exposure <= 2.0) of systemd/fieldtrackd.service;
# 2. `cmake --install` into a DESTDIR: the layout, and a changed config kept on a second install;
# 3. `cpack -G DEB`: the package's control data (dependencies, conffiles, scripts) and contents,
#    with the Debian basics: man pages and changelog gzipped -9n, the DEP-5 copyright file, the
#    changelog's version the package's, the bash completion;
# then, in a throwaway root (below):
# 4. `dpkg -i`: files, the man pages formatting without warnings, the completion loading, the
#    fieldtrack user, the unit enabled, `systemd-analyze verify`, a changed conffile kept on
#    reinstall;
# 5. the daemon started with the installed unit's ExecStart line, as the unit would run it (user
#    fieldtrack, group dialout, runtime and state directories, NOTIFY_SOCKET and WATCHDOG_USEC to a
#    listener here), against the simulated turntable: READY=1 and WATCHDOG=1 arrive, an operator in
#    group fieldtrack gets a status reply, a user outside it is refused, SIGTERM ends it with status 0;
# 6. `dpkg -r` and `dpkg -P`: what each removes and keeps.
#
# Steps 4-6 install, purge and run the package for real, and a purge deletes /var/lib/fieldtrack,
# which on a vehicle is its calibration store. So they never run on this machine's own root: the
# script enters a private mount namespace, mounts an overlay whose lower layer is / and whose upper
# layer is a tmpfs, gives it fresh /run and /tmp, and chroots into it. dpkg, sysusers and the daemon
# see a complete system, every write lands in the tmpfs, and the namespace and its mounts vanish when
# the check ends. Two runs at once each have their own overlay, /run included, so nothing collides.
# Needs root (mount namespaces and overlayfs). systemd need not be PID 1.
set -euo pipefail

unit=fieldtrackd.service
unit_installed=/usr/lib/systemd/system/$unit
wants=/etc/systemd/system/multi-user.target.wants/$unit
conffile=/etc/fieldtrack/fieldtrackd.json
# The Debian basics: man pages, the completion, copyright and changelog (systemd/CMakeLists.txt).
man_pages=(/usr/share/man/man8/fieldtrackd.8.gz /usr/share/man/man1/fieldtrack.1.gz
  /usr/share/man/man1/fieldtrack-sim.1.gz /usr/share/man/man5/fieldtrackd.json.5.gz)
completion=/usr/share/bash-completion/completions/fieldtrack
copyright=/usr/share/doc/fieldtrack/copyright
changelog=/usr/share/doc/fieldtrack/changelog.Debian.gz
debian_basics=("${man_pages[@]}" "$completion" "$copyright" "$changelog")
socket=/run/fieldtrack/control.sock
# Debian's python3 (tools/setup.sh), also for the unprivileged users below, whatever PATH says.
python3=/usr/bin/python3

step() { printf '\ncheck-package: == %s\n' "$*"; }
ok() { printf 'check-package: ok: %s\n' "$*"; }
fail() {
  printf '\ncheck-package: FAILED: %s\n' "$*" >&2
  exit 1
}
need_file() { [ -e "$1" ] || fail "$2: $1 is missing"; }
# gzip -9n, as Debian policy wants: no file name or time stamp in the header (RFC 1952: FLG bit 3
# FNAME clear, MTIME 0), maximum compression (XFL 2).
need_gzip_9n() {
  "$python3" - "$1" <<'EOF' || fail "$2: $1 is not compressed with gzip -9n"
import sys
head = open(sys.argv[1], "rb").read(10)
sys.exit(0 if len(head) == 10 and head[:3] == b"\x1f\x8b\x08" and not head[3] & 0x08
         and head[4:8] == b"\0\0\0\0" and head[8] == 2 else 1)
EOF
}
need_absent() { if [ -e "$1" ] || [ -L "$1" ]; then fail "$2: $1 is still there"; fi; }

pids=()
tmp=
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do # each gets 5 s to finish, then SIGKILL
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  if [ -n "$tmp" ]; then rm -rf "$tmp"; fi
}
trap cleanup EXIT
make_tmp() {
  tmp=$(mktemp -d /tmp/fieldtrack-check.XXXXXX)
  chmod 0755 "$tmp" # the daemon and the simulator run as fieldtrack and use sockets and links in here
}

# In the new mount namespace: the overlay root, then steps 4-6 chrooted into it.
#   enter_throwaway_root SCRATCH_DIR DEB SCRIPT
enter_throwaway_root() {
  local scratch=$1 deb=$2 script=$3
  mount -t tmpfs -o mode=0755 fieldtrack-check "$scratch" || fail "cannot mount a tmpfs on $scratch"
  mkdir -p "$scratch/upper" "$scratch/work" "$scratch/root"
  mount -t overlay fieldtrack-check -o "lowerdir=/,upperdir=$scratch/upper,workdir=$scratch/work" "$scratch/root" \
    || fail "cannot mount an overlay of / (is overlayfs available?)"
  local r=$scratch/root
  mount --rbind /dev "$r/dev"
  mount -t proc proc "$r/proc"
  mount --rbind /sys "$r/sys"
  mount -t tmpfs -o mode=0755 run "$r/run"
  mount -t tmpfs -o mode=1777 tmp "$r/tmp"
  mkdir -p "$r/tmp/check"
  cp "$deb" "$script" "$r/tmp/check/"
  exec chroot "$r" /bin/bash "/tmp/check/$(basename "$script")" --installed "/tmp/check/$(basename "$deb")"
}

# Steps 4-6, inside the throwaway root.
#   check_installed DEB
check_installed() {
  local deb=$1
  make_tmp
  # --- 4. dpkg -i --------------------------------------------------------------------------------------
  if dpkg-query -W -f='${Status}' fieldtrack 2>/dev/null | grep -q 'installed\|config-files'; then
    # The machine has the package: purge it in the overlay only, so the check starts from nothing.
    step "purging this machine's fieldtrack package inside the throwaway root"
    dpkg -P fieldtrack </dev/null || fail "dpkg -P of the fieldtrack package installed before (in the throwaway root)"
  fi
  step "dpkg -i $(basename "$deb")"
  dpkg -i "$deb" </dev/null || fail "dpkg -i $deb"
  for f in /usr/bin/fieldtrackd /usr/bin/fieldtrack /usr/bin/fieldtrack-sim "$unit_installed" /usr/lib/sysusers.d/fieldtrack.conf "$conffile" \
    /usr/share/doc/fieldtrack/README.md /usr/share/doc/fieldtrack/examples/99-fieldtrack-turntable.rules \
    /usr/share/doc/fieldtrack/examples/marks.json "${debian_basics[@]}"; do
    need_file "$f" "dpkg -i"
  done
  for page in "${man_pages[@]}"; do
    # What man(1) shows: groff's warnings (-ww) are problems in the page.
    warnings=$(zcat "$page" | groff -man -ww -z 2>&1) || fail "dpkg -i: groff cannot format $page"
    [ -z "$warnings" ] || fail "dpkg -i: $page: $warnings"
  done
  loaded=$(bash -c 'source "$1" && complete -p fieldtrack' bash "$completion") \
    || fail "dpkg -i: sourcing $completion defines no completion for fieldtrack"
  [ "$loaded" = "complete -F _fieldtrack fieldtrack" ] || fail "dpkg -i: $completion defines '$loaded'"
  # shellcheck disable=SC2016 # expanded by the inner bash
  offered=$(bash -c 'source "$1"; COMP_WORDS=(fieldtrack calib ""); COMP_CWORD=2; _fieldtrack; echo "${COMPREPLY[*]}"' \
    bash "$completion")
  [[ " $offered " == *" sight "* ]] || fail "dpkg -i: the completion of 'fieldtrack calib ' offers '$offered', no sight"
  ok "man pages format without warnings; completion of 'fieldtrack calib ': $offered"
  getent passwd fieldtrack >/dev/null || fail "dpkg -i: no user fieldtrack (postinst's systemd-sysusers)"
  getent group fieldtrack >/dev/null || fail "dpkg -i: no group fieldtrack"
  [ "$(id -gn fieldtrack)" = fieldtrack ] || fail "dpkg -i: user fieldtrack's primary group is not fieldtrack"
  uid=$(id -u fieldtrack)
  gid=$(getent group fieldtrack | cut -d: -f3)
  ((uid < 1000)) || fail "dpkg -i: fieldtrack has uid $uid, not a system uid"
  ok "files in place; user fieldtrack uid $uid gid $gid"

  [ -L "$wants" ] || fail "dpkg -i: the unit is not enabled ($wants missing; postinst's deb-systemd-helper enable)"
  enabled=$(systemctl is-enabled "$unit" 2>&1 || true)
  [ "$enabled" = enabled ] || fail "dpkg -i: systemctl is-enabled $unit says '$enabled'"
  ok "enabled: $wants -> $(readlink "$wants")"

  step "systemd-analyze verify $unit_installed"
  # verify also loads the units this one refers to; only its own findings count.
  systemd-analyze verify --man=no "$unit_installed" >"$tmp/verify.txt" 2>&1 || true
  cat "$tmp/verify.txt"
  if grep -q "$unit" "$tmp/verify.txt"; then fail "systemd-analyze verify found problems in $unit"; fi
  systemd-analyze verify --man=no "$unit_installed" >/dev/null 2>&1 \
    || fail "systemd-analyze verify $unit_installed exits non-zero"
  ok "systemd-analyze verify: no findings"

  step "a changed conffile survives reinstalling the package"
  pose_port=$("$python3" -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  publish_port=$("$python3" -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  # The administrator's change: free ports (other daemons may run here) and the simulator's pty below.
  "$python3" - "$conffile" "$tmp/turntable" "$pose_port" "$publish_port" <<'EOF'
import json, sys
path, device, pose_port, publish_port = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
with open(path) as f:
    config = json.load(f)
config["device"]["serial"]["device_path"] = device
config["pose"] = {"port": pose_port}
config["publish"] = {"port": publish_port}
config["log"] = {"level": "debug"}
with open(path, "w") as f:
    json.dump(config, f, indent=2)
    f.write("\n")
EOF
  changed=$(sha256sum "$conffile")
  dpkg -i "$deb" </dev/null || fail "reinstalling $deb with a changed $conffile"
  [ "$(sha256sum "$conffile")" = "$changed" ] || fail "reinstalling the package replaced the changed $conffile"
  ok "kept: $(tr -d '\n ' <"$conffile")"

  # --- 5. the daemon, started as the unit starts it ---------------------------------------------------
  step "the daemon started with the unit's ExecStart line"
  exec_start=$(sed -n 's/^ExecStart=//p' "$unit_installed")
  [ -n "$exec_start" ] || fail "no ExecStart= line in $unit_installed"
  case "$exec_start" in [-@:+!]*) fail "ExecStart has a prefix this check does not emulate: $exec_start" ;; esac
  read -ra exec_argv <<<"$exec_start"
  unit_value() { sed -n "s/^$1=//p" "$unit_installed" | tail -n 1; }
  if [ "$(unit_value User)" != fieldtrack ] || [ "$(unit_value Group)" != fieldtrack ]; then
    fail "the unit does not run as User=fieldtrack Group=fieldtrack"
  fi
  supplementary=$(unit_value SupplementaryGroups)
  run_umask=$(unit_value UMask)
  runtime_mode=$(unit_value RuntimeDirectoryMode)
  state_mode=$(unit_value StateDirectoryMode)

  # What systemd does before ExecStart: RuntimeDirectory= and StateDirectory=, owned by the user.
  install -d -m "$runtime_mode" -o fieldtrack -g fieldtrack /run/fieldtrack
  install -d -m "$state_mode" -o fieldtrack -g fieldtrack /var/lib/fieldtrack
  as_daemon=(setpriv --reuid=fieldtrack --regid=fieldtrack --groups="$supplementary" --inh-caps=-all
    --bounding-set=-all --no-new-privs --)

  # The simulated turntable (stream protocol, the config's baud), its pty owned by fieldtrack.
  install -d -o fieldtrack -g fieldtrack "$tmp/sim"
  baud=$("$python3" -c 'import json,sys; print(json.load(open(sys.argv[1]))["device"]["serial"]["baud"])' "$conffile")
  "${as_daemon[@]}" /usr/bin/fieldtrack-sim --protocol stream --baud "$baud" --link-dir "$tmp/sim" \
    >"$tmp/sim.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 50); do
    link=$(find "$tmp/sim" -type l -print -quit)
    [ -n "$link" ] && break
    sleep 0.1
  done
  [ -n "$link" ] || { cat "$tmp/sim.log" >&2; fail "fieldtrack-sim made no pty link in $tmp/sim"; }
  ln -s "$link" "$tmp/turntable"

  # The service manager's end of sd_notify: every datagram, one line per assignment.
  "$python3" - "$tmp/notify.sock" "$tmp/notify.log" <<'EOF' &
import os, socket, sys
path, log = sys.argv[1], sys.argv[2]
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
os.chmod(path, 0o666)
s.settimeout(120)
with open(log, "a", buffering=1) as out:
    while True:
        try:
            data = s.recv(4096)
        except socket.timeout:
            break
        for line in data.decode(errors="replace").splitlines():
            out.write(line + "\n")
EOF
  pids+=($!)
  for _ in $(seq 50); do [ -S "$tmp/notify.sock" ] && break; sleep 0.1; done
  [ -S "$tmp/notify.sock" ] || fail "the notify listener did not bind $tmp/notify.sock"
  : >"$tmp/notify.log"

  echo "check-package: running as fieldtrack (groups $supplementary, umask $run_umask): ${exec_argv[*]}"
  # WATCHDOG_PID is the daemon's own pid: setpriv execs, so the shell's $$ becomes fieldtrackd.
  (umask "$run_umask" && exec env -i PATH=/usr/bin:/bin LANG=C.UTF-8 NOTIFY_SOCKET="$tmp/notify.sock" \
    WATCHDOG_USEC=2000000 sh -c 'WATCHDOG_PID=$$ exec "$@"' sh "${as_daemon[@]}" "${exec_argv[@]}") \
    >"$tmp/daemon.log" 2>&1 &
  daemon=$!
  pids+=("$daemon")
  daemon_failed() {
    echo "--- daemon output:" >&2
    cat "$tmp/daemon.log" >&2
    echo "--- sd_notify messages:" >&2
    cat "$tmp/notify.log" >&2
    fail "$*"
  }
  for _ in $(seq 150); do
    grep -qx 'READY=1' "$tmp/notify.log" && break
    kill -0 "$daemon" 2>/dev/null || daemon_failed "the daemon exited before READY=1"
    sleep 0.1
  done
  grep -qx 'READY=1' "$tmp/notify.log" || daemon_failed "no READY=1 within 15 s"
  ok "READY=1"
  sleep 3 # the watchdog interval is 2 s here: WATCHDOG=1 every second
  kill -0 "$daemon" 2>/dev/null || daemon_failed "the daemon exited after READY=1"
  watchdogs=$(grep -cx 'WATCHDOG=1' "$tmp/notify.log" || true)
  ((watchdogs >= 2)) || daemon_failed "$watchdogs WATCHDOG=1 in 3 s with WATCHDOG_USEC=2000000"
  ok "$watchdogs WATCHDOG=1 in 3 s"

  [ -S "$socket" ] || daemon_failed "no control socket $socket"
  # shellcheck disable=SC2012 # ls -ld is the simplest view of mode, owner and group here
  ls -ld /run/fieldtrack "$socket"
  [ "$(stat -c '%a %U %G' "$socket")" = "660 fieldtrack fieldtrack" ] \
    || daemon_failed "$socket is not mode 660 fieldtrack:fieldtrack"

  # An operator: an unnamed uid whose groups include fieldtrack (as after `adduser NAME fieldtrack`).
  operator=(setpriv --reuid=64990 --regid=64990 --groups="$gid" --no-new-privs --)
  outsider=(setpriv --reuid=64991 --regid=64991 --clear-groups --no-new-privs --)
  echo "check-package: fieldtrack status --json --socket $socket, as uid 64990 in group fieldtrack"
  "${operator[@]}" /usr/bin/fieldtrack status --json --socket "$socket" >"$tmp/status.json" 2>"$tmp/status.err" \
    || { cat "$tmp/status.err" >&2; daemon_failed "fieldtrack status as a member of group fieldtrack"; }
  "$python3" - "$tmp/status.json" "$daemon" "$tmp/turntable" <<'EOF' || daemon_failed "the status reply is not what the running daemon should report"
import json, sys
status = json.load(open(sys.argv[1]))
status = status.get("result", status)
pid, device = int(sys.argv[2]), sys.argv[3]
problems = []
if status.get("pid") != pid:
    problems.append("pid %s, expected %d" % (status.get("pid"), pid))
if status["device"]["path"] != device:
    problems.append("device.path %s, expected %s" % (status["device"]["path"], device))
if status["device"]["state"] != "connected":
    problems.append("device.state %s (last_error %r), expected connected"
                    % (status["device"]["state"], status["device"].get("last_error")))
if not status["store"]["directory"].startswith("/var/lib/fieldtrack"):
    problems.append("store.directory %s is not under /var/lib/fieldtrack" % status["store"]["directory"])
for p in problems:
    print("check-package: status: " + p, file=sys.stderr)
print("check-package: status: version %s, device %s %s at %s Hz, store %s" % (
    status.get("version"), status["device"]["path"], status["device"]["state"],
    status["device"].get("sample_rate_hz"), status["store"]["directory"]))
sys.exit(1 if problems else 0)
EOF
  ok "status answered to a member of group fieldtrack"
  # Exit 3 only for EACCES: any other failure to connect would prove nothing about the permissions.
  outsider_rc=0
  "${outsider[@]}" "$python3" -c $'import socket, sys\ns = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)\ntry:\n    s.connect(sys.argv[1])\nexcept PermissionError:\n    sys.exit(3)' \
    "$socket" 2>"$tmp/outsider.err" || outsider_rc=$?
  case "$outsider_rc" in
    3) ;;
    0) daemon_failed "a user outside group fieldtrack could connect to $socket" ;;
    *) cat "$tmp/outsider.err" >&2; daemon_failed "the outsider's connect failed for another reason than EACCES" ;;
  esac
  ok "a user outside group fieldtrack cannot connect"

  kill -TERM "$daemon"
  rc=0
  wait "$daemon" || rc=$?
  ((rc == 0)) || daemon_failed "the daemon exited with status $rc after SIGTERM"
  grep -qx 'STOPPING=1' "$tmp/notify.log" && echo "check-package: (STOPPING=1 sent)"
  ok "SIGTERM: exit status 0"

  # --- 6. dpkg -r, dpkg -P -------------------------------------------------------------------------------
  step "dpkg -r fieldtrack"
  dpkg -r fieldtrack </dev/null || fail "dpkg -r fieldtrack"
  for f in /usr/bin/fieldtrack /usr/bin/fieldtrack-sim /usr/bin/fieldtrackd "$unit_installed" \
    /usr/lib/sysusers.d/fieldtrack.conf /usr/share/doc/fieldtrack "${man_pages[@]}" "$completion"; do
    need_absent "$f" "dpkg -r"
  done
  need_file "$conffile" "dpkg -r (a removed package keeps its conffiles)"
  dpkg-query -W -f='${Status}' fieldtrack | grep -q 'config-files' || fail "dpkg -r: package not in state config-files"
  [ "$(readlink /etc/systemd/system/$unit || true)" = /dev/null ] || fail "dpkg -r: the removed unit is not masked"
  ok "programs, unit, docs, man pages and completion gone; conffile kept; unit masked"

  step "dpkg -P fieldtrack"
  dpkg -P fieldtrack </dev/null || fail "dpkg -P fieldtrack"
  for f in "$conffile" /etc/fieldtrack "$wants" /etc/systemd/system/$unit /var/lib/fieldtrack /run/fieldtrack; do
    need_absent "$f" "dpkg -P"
  done
  if dpkg-query -W -f='${Status}' fieldtrack 2>/dev/null | grep -q 'installed\|config-files'; then
    fail "dpkg -P: dpkg still knows the package"
  fi
  ok "conffile, enablement, state and runtime directories gone (user fieldtrack stays, as Debian keeps system users)"

}

# What the throwaway root must leave untouched on this machine: dpkg's view of the package, the
# config and the calibration store, the users.
machine_state() {
  dpkg-query -W -f='${Status} ${Version}\n' fieldtrack 2>&1 || true
  ls -la --time-style=+%s /etc/fieldtrack /var/lib/fieldtrack 2>&1 || true
  getent passwd fieldtrack || true
  sha256sum /etc/passwd /etc/group
}

# Steps 1-3 on this machine (they write only below a temporary directory), then 4-6 in the
# throwaway root.
#   check_build BUILD_DIR
check_build() {
  local root build
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  build=$(cd "$1" && pwd)
  local unit_src="$root/systemd/$unit"
  for tool in systemd-analyze cpack dpkg dpkg-deb dpkg-shlibdeps dpkg-parsechangelog groff "$python3" setpriv unshare \
    chroot; do
    command -v "$tool" >/dev/null || fail "$tool not found (tools/setup.sh installs what this needs)"
  done
  make_tmp

  # --- 1. the unit's hardening -------------------------------------------------------------------
  step "systemd-analyze security --offline=yes --threshold=20 systemd/$unit"
  if ! systemd-analyze security --offline=yes --threshold=20 "$unit_src" >"$tmp/security.txt" 2>&1; then
    cat "$tmp/security.txt" >&2
    fail "exposure of $unit above 2.0 (or the unit does not parse)"
  fi
  grep -F '✗' "$tmp/security.txt" || true
  exposure=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' "$tmp/security.txt")
  [ -n "$exposure" ] || fail "no 'Overall exposure level' line in systemd-analyze security's output"
  ok "exposure $exposure (threshold 2.0)"

  # --- 2. cmake --install --------------------------------------------------------------------------
  step "cmake --install $build --prefix /usr with DESTDIR=$tmp/destdir"
  dest="$tmp/destdir"
  DESTDIR="$dest" cmake --install "$build" --prefix /usr >"$tmp/install.log" 2>&1 \
    || { cat "$tmp/install.log" >&2; fail "cmake --install"; }
  for f in usr/bin/fieldtrack usr/bin/fieldtrack-sim usr/lib/systemd/system/$unit usr/lib/sysusers.d/fieldtrack.conf \
    etc/fieldtrack/fieldtrackd.json usr/share/doc/fieldtrack/README.md usr/share/doc/fieldtrack/config.md \
    usr/share/doc/fieldtrack/examples/99-fieldtrack-turntable.rules usr/share/doc/fieldtrack/examples/marks.json \
    "${debian_basics[@]#/}"; do
    need_file "$dest/$f" "cmake --install"
  done
  for f in "${man_pages[@]}" "$changelog"; do need_gzip_9n "$dest$f" "cmake --install"; done
  if [ -x "$build/bin/fieldtrackd" ]; then need_file "$dest/usr/bin/fieldtrackd" "cmake --install"; fi
  grep -qx 'ExecStart=/usr/bin/fieldtrackd --config /etc/fieldtrack/fieldtrackd.json' "$dest/usr/lib/systemd/system/$unit" \
    || fail "cmake --install: the installed unit's ExecStart is not /usr/bin/fieldtrackd --config $conffile"
  echo '{"changed": "by the administrator"}' >"$dest$conffile"
  DESTDIR="$dest" cmake --install "$build" --prefix /usr >"$tmp/install.log" 2>&1 \
    || { cat "$tmp/install.log" >&2; fail "second cmake --install"; }
  grep -q 'by the administrator' "$dest$conffile" || fail "cmake --install overwrote a changed $conffile"
  grep -F 'Keeping:' "$tmp/install.log" || fail "cmake --install did not say it kept $conffile"
  ok "layout in place; a changed config is kept"

  # --- 3. cpack --------------------------------------------------------------------------------------
  step "cpack -G DEB in $build"
  (cd "$build" && cpack -G DEB) >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB"; }
  deb=$(sed -n 's/^CPack: - package: \(.*\.deb\) generated\.$/\1/p' "$tmp/cpack.log" | tail -n 1)
  if [ -z "$deb" ] || [ ! -f "$deb" ]; then
    cat "$tmp/cpack.log" >&2
    fail "cpack named no .deb it generated"
  fi
  dpkg-deb --info "$deb" >"$tmp/info.txt" || fail "dpkg-deb --info $deb"
  dpkg-deb --contents "$deb" >"$tmp/contents.txt" || fail "dpkg-deb --contents $deb"
  sed -n 's/^ \(Package\|Version\|Architecture\|Depends\): /  \1: /p' "$tmp/info.txt"
  grep -q '^ Package: fieldtrack$' "$tmp/info.txt" || fail "the package is not named fieldtrack"
  for dep in libserial libspdlog libsystemd0 libstdc++6 systemd init-system-helpers; do
    grep -q "^ Depends:.*$dep" "$tmp/info.txt" || fail "the package does not depend on $dep"
  done
  for part in conffiles postinst prerm postrm; do
    grep -qE "^ +[0-9]+ bytes, +[0-9]+ lines +\*? *$part( |$)" "$tmp/info.txt" \
      || fail "the package has no $part (CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA)"
  done
  dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx "$conffile" \
    || fail "$conffile is not in the package's conffiles"
  if ! grep -q ' \./usr/bin/fieldtrackd$' "$tmp/contents.txt"; then
    fail "the package has no /usr/bin/fieldtrackd (systemd/CMakeLists.txt install(TARGETS))"
  fi
  # The Debian basics, as files of the package (mode 644), the compressed ones -9n.
  for f in "${debian_basics[@]}"; do
    grep -qE "^-rw-r--r-- .* \.$f\$" "$tmp/contents.txt" || fail "the package has no file .$f of mode 644"
  done
  mkdir "$tmp/deb"
  dpkg-deb --extract "$deb" "$tmp/deb" || fail "dpkg-deb --extract $deb"
  for f in "${man_pages[@]}" "$changelog"; do need_gzip_9n "$tmp/deb$f" "the package"; done
  head -n 1 "$tmp/deb$copyright" | grep -qx 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' \
    || fail "$copyright is not in the DEP-5 format (its first line is not the Format: URL)"
  grep -qx 'Files: \*' "$tmp/deb$copyright" || fail "$copyright has no 'Files: *' paragraph"
  zcat "$tmp/deb$changelog" >"$tmp/changelog"
  changelog_version=$(dpkg-parsechangelog -l "$tmp/changelog" -S Version) \
    || fail "dpkg-parsechangelog cannot read $changelog"
  package_version=$(sed -n 's/^ Version: //p' "$tmp/info.txt")
  [ "$changelog_version" = "$package_version" ] \
    || fail "$changelog's newest entry is version $changelog_version, the package is $package_version"
  ok "$deb (man pages, completion, copyright, changelog $changelog_version)"


  step "steps 4-6 in a throwaway root (overlay of / in a private mount namespace)"
  mkdir "$tmp/scratch"
  local before after
  before=$(machine_state)
  unshare --mount --propagation private -- "$BASH" "${BASH_SOURCE[0]}" --enter "$tmp/scratch" "$deb" \
    || fail "the installed package's checks failed (above)"
  after=$(machine_state)
  [ "$before" = "$after" ] || fail "this machine's own fieldtrack state changed during the check:
$before
---
$after"
  ok "this machine's own package state, /etc/fieldtrack, /var/lib/fieldtrack and users are as before"
  printf '\ncheck-package: all checks passed (exposure %s)\n' "$exposure"
}

[ "$(id -u)" -eq 0 ] || fail "run as root: the check needs a mount namespace for its throwaway root"
case "${1:?usage: tools/check-package.sh BUILD_DIR}" in
  --enter) enter_throwaway_root "$2" "$3" "${BASH_SOURCE[0]}" ;;
  --installed) check_installed "$2" ;;
  *) check_build "$1" ;;
esac
