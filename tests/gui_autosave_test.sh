#!/usr/bin/env bash
# GUI test of autosave recovery after a kill: start mrt-editor on an empty level under Xvfb,
# place two modules with real key presses and clicks (xdotool), wait for the autosave, kill the
# process with SIGKILL (no chance to clean up), start it again and check that it offers the
# autosave, that "Recover" brings back exactly the two modules, and that the level is marked
# unsaved. Exit 77 (ctest SKIP_RETURN_CODE) when xvfb-run or xdotool is missing.
#   gui_autosave_test.sh MRT_EDITOR OUTPUT_DIR
set -euo pipefail
editor="$1"
out="$2"

if [ "${MRT_GUI_TEST_INNER:-}" != 1 ]; then
    for tool in xvfb-run xdotool import python3; do
        if ! command -v "$tool" >/dev/null; then
            echo "SKIP: $tool is not installed"
            exit 77
        fi
    done
    export MRT_GUI_TEST_INNER=1
    exec xvfb-run -a -s "-screen 0 1280x720x24" "$0" "$@"
fi

mkdir -p "$out"
work="$(mktemp -d)"
export HOME="$work/home" XDG_STATE_HOME="$work/state" XDG_CONFIG_HOME="$work/config"
mkdir -p "$HOME"
ui="$work/ui.json"
pid=""
cleanup() { [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

fail() {
    echo "FAIL: $*"
    import -window root "$out/gui_autosave_failure.png" 2>/dev/null || true
    cat "$out/editor_autosave.log"
    exit 1
}
uival() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$ui" "$1" 2>/dev/null || true; }
pos() { python3 -c "import json,sys; p=json.load(open(sys.argv[1]))[sys.argv[2]]; print(int(p[0]), int(p[1]))" "$ui" "$1"; }
wait_for() {
    for _ in $(seq 1 150); do
        [ "$(uival "$1")" = "$2" ] && return 0
        sleep 0.1
    done
    fail "waited for $1 == $2, have '$(uival "$1")'"
}
click() {
    read -r x y < <(pos "$1")
    xdotool mousemove "$x" "$y"
    sleep 0.3
    xdotool click 1
    sleep 0.4
}
start() {
    rm -f "$ui"
    "$editor" --autosave-seconds 1 --ui-map "$ui" >>"$out/editor_autosave.log" 2>&1 &
    pid=$!
    for _ in $(seq 1 300); do [ -s "$ui" ] && break; sleep 0.1; done
    [ -s "$ui" ] || fail "the editor did not start"
}

: >"$out/editor_autosave.log"
start
wait_for cells 0
wait_for recovery_open False
xdotool mousemove 640 360
sleep 0.5
xdotool key b; sleep 0.4          # place tool
xdotool key 2; sleep 0.4          # corridor
click map_cell_0_0
wait_for cells 1
xdotool key z; sleep 0.4          # rotate the palette: 90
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
