#!/usr/bin/env bash
# Runs urbanvoro-gui under Xvfb (or with no display at all) and checks its exit
# status, then runs each following check command (separated by --).
#   run_gui_test.sh expect|nodisplay CODE -- GUI ARGS... [-- CHECK...]...
# Environment: GUI (the program), XVFB_RUN, OUT (output folder).
set -uo pipefail
mode=$1 want=$2
shift 3
args=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do args+=("$1"); shift; done
mkdir -p "$OUT"
if [ "$mode" = nodisplay ]; then
  env -u DISPLAY -u WAYLAND_DISPLAY "$GUI" "${args[@]}" 2>&1
else
  "$XVFB_RUN" -a -s "-screen 0 1280x1024x24" "$GUI" "${args[@]}" 2>&1
fi
rc=$?
if [ "$rc" != "$want" ]; then
  echo "FAILED: urbanvoro-gui exited with $rc, expected $want"
  exit 1
fi
while [ $# -gt 0 ]; do
  shift  # the --
  check=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do check+=("$1"); shift; done
  "${check[@]}" || { echo "FAILED: ${check[*]}"; exit 1; }
done
echo "ok"
