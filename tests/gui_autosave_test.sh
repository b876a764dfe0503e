#!/usr/bin/env bash
# GUI test of autosave recovery after a kill: start mrt-editor on an empty level under Xvfb,
# place two modules with real key presses and clicks (xdotool), wait for the autosave, kill the
# process with SIGKILL (no chance to clean up), start it again and check that it offers the
# autosave, that "Recover" brings back exactly the two modules, and that the level is marked
# unsaved. Exit 77 (ctest SKIP_RETURN_CODE) when xvfb-run or xdotool is missing.
#   gui_autosave_test.sh MRT_EDITOR OUTPUT_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/gui_lib.sh" "$@"
log="$out/editor_autosave.log"
failure_png=gui_autosave_failure.png
pid=""
cleanup() { [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

start() {
    rm -f "$ui"
    "$editor" --autosave-seconds 1 --ui-map "$ui" >>"$log" 2>&1 &
    pid=$!
    wait_started
}

: >"$log"
start
wait_for cells 0
wait_for recovery_open False
xdotool mousemove 640 360
sleep 0.5
key b                             # place tool
key 2                             # corridor
click map_cell_0_0
wait_for cells 1
key z                             # rotate the palette: 90
click map_cell_1_0
wait_for cells 2

# The autosave of the untitled level, with both modules in it.
autosave=""
for _ in $(seq 1 100); do
    autosave="$(find "$XDG_STATE_HOME" -name '*.autosave' | head -n 1)"
    if [ -n "$autosave" ] && python3 -c "import json,sys; sys.exit(len(json.load(open(sys.argv[1]))['cells']) != 2)" "$autosave" 2>/dev/null; then
        break
    fi
    autosave=""
    sleep 0.1
done
[ -n "$autosave" ] || fail "no autosave with 2 cells under $XDG_STATE_HOME"

kill -9 "$pid"
wait "$pid" 2>/dev/null || true
pid=""

start
wait_for recovery_open True
wait_for cells 0
sleep 0.5
import -window root "$out/gui_autosave_prompt.png"
click recover_button
wait_for cells 2
wait_for dirty True
wait_for recovery_open False
kill -9 "$pid"
pid=""
echo "PASS: the autosave was offered after SIGKILL and recovered both modules ($autosave)"
