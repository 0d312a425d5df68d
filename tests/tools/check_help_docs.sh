#!/usr/bin/env bash
# The man pages and the bash completion against the programs' own --help, so that neither drifts
# from the real command lines:
#   check_help_docs.sh SOURCE_DIR BIN_DIR
# - every long option of `P --help` (each program, each fieldtrack verb and calib command) is in
#   P's man page;
# - the completion offers exactly fieldtrack's verbs, calib's commands, and each one's long options.
set -euo pipefail
src=$1
bin=$2
failures=0
problem() {
  echo "check_help_docs: $*" >&2
  failures=$((failures + 1))
}

# The long options of a help text: the lines that start with one (or with "-h, ").
long_options() { "$@" --help | sed -n 's/^  \(-[a-zA-Z], \)\{0,1\}\(--[a-z][a-z-]*\).*/\2/p' | sort -u; }
# The names listed under "verbs:" or "commands:" in a help text.
listed() { "$@" --help | sed -n '/^\(verbs\|commands\):$/,/^$/p' | sed -n 's/^  \([a-z][a-z-]*\).*/\1/p' | sort -u; }

# --- man pages ---------------------------------------------------------------------------------------
man_has() { # PAGE OPTION: roff writes each '-' of an option as '\-'
  grep -qF -- "${2//-/\\-}" "$src/docs/man/$1"
}
check_page() {
  local page=$1 option
  shift
  for option in $(long_options "$@"); do
    man_has "$page" "$option" || problem "docs/man/$page does not mention $option of '${*##*/} --help'"
  done
}
check_page fieldtrackd.8 "$bin/fieldtrackd"
check_page fieldtrack-sim.1 "$bin/fieldtrack-sim"
check_page fieldtrack.1 "$bin/fieldtrack"
verbs=$(listed "$bin/fieldtrack")
commands=$(listed "$bin/fieldtrack" calib)
if [ -z "$verbs" ] || [ -z "$commands" ]; then problem "no verbs or calib commands found in the help texts"; fi
for verb in $verbs; do
  grep -q "^\.SS $verb$" "$src/docs/man/fieldtrack.1" || problem "fieldtrack.1 has no section for verb $verb"
  [ "$verb" = calib ] || check_page fieldtrack.1 "$bin/fieldtrack" "$verb"
done
for command in $commands; do
  grep -q "calib $command" "$src/docs/man/fieldtrack.1" || problem "fieldtrack.1 does not describe calib $command"
  check_page fieldtrack.1 "$bin/fieldtrack" calib "$command"
done

# --- bash completion ---------------------------------------------------------------------------------
# shellcheck source=/dev/null # the completion, checked on its own
source "$src/tools/cli/fieldtrack.bash-completion"
complete_words() { # the completion's offers after the words given, for an empty current word
  COMP_WORDS=(fieldtrack "$@" "")
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  _fieldtrack
  printf '%s\n' "${COMPREPLY[@]}" | sort -u
}
complete_options() { # ... and for a current word "--"
  COMP_WORDS=(fieldtrack "$@" --)
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  _fieldtrack
  printf '%s\n' "${COMPREPLY[@]}" | sort -u
}
same() { # WHAT EXPECTED ACTUAL
  [ "$2" = "$3" ] || problem "completion of $1: offers [$(tr '\n' ' ' <<<"$3")], the help lists [$(tr '\n' ' ' <<<"$2")]"
}
same "fieldtrack" "$(printf '%s\n' "$verbs" "$(long_options "$bin/fieldtrack")" | sort -u)" "$(complete_words)"
same "fieldtrack calib" "$(printf '%s\n' "$commands" "$(long_options "$bin/fieldtrack" calib)" | sort -u)" \
  "$(complete_words calib)"
for verb in $verbs; do
  [ "$verb" = calib ] && continue
  same "fieldtrack $verb --" "$(long_options "$bin/fieldtrack" "$verb")" "$(complete_options "$verb")"
done
for command in $commands; do
  same "fieldtrack calib $command --" "$(long_options "$bin/fieldtrack" calib "$command")" \
    "$(complete_options calib "$command")"
done
# A value is not taken for the verb, and an option taking a file offers files.
same "fieldtrack calib commit --note x --" "$(long_options "$bin/fieldtrack" calib commit)" \
  "$(complete_options calib commit --note x)"
COMP_WORDS=(fieldtrack calibrate --points "$src/docs/examples/marks.j")
COMP_CWORD=3
_fieldtrack
same "fieldtrack calibrate --points FILE" "$src/docs/examples/marks.json" "${COMPREPLY[*]}"

if ((failures > 0)); then
  echo "check_help_docs: $failures problems" >&2
  exit 1
fi
echo "check_help_docs: man pages and completion agree with every --help"
