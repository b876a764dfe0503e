#!/usr/bin/env bash
# GUI test of mrt-editor under Xvfb, driven by real key presses and clicks (xdotool):
# start on an empty level, place and rotate modules, add a light, undo once, save with Ctrl+S
# to a given path, quit; then check the saved file holds exactly the expected cells and light.
# A screenshot is kept in OUTPUT_DIR. Exit 77 (ctest SKIP_RETURN_CODE) when xvfb-run or xdotool
# is missing.
#   gui_test.sh MRT_EDITOR OUTPUT_DIR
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
saved="$work/saved level.json"
ui="$work/ui.json"
"$editor" --validation --ui-map "$ui" >"$out/editor.log" 2>&1 &
pid=$!
cleanup() { kill "$pid" 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT

fail() {
    echo "FAIL: $*"
    import -window root "$out/gui_failure.png" 2>/dev/null || true
    cat "$out/editor.log"
    exit 1
}
# Value of a key of the UI map the editor writes every frame.
uival() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$ui" "$1" 2>/dev/null || true; }
pos() { python3 -c "import json,sys; p=json.load(open(sys.argv[1]))[sys.argv[2]]; print(int(p[0]), int(p[1]))" "$ui" "$1"; }
# Wait until the UI map says key == value.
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
key() {
    xdotool key "$@"
    sleep 0.4
}

for _ in $(seq 1 300); do [ -s "$ui" ] && break; sleep 0.1; done
[ -s "$ui" ] || fail "the editor did not start"
wait_for cells 0
xdotool mousemove 640 360
sleep 0.5

key b                  # place tool
key 2                  # corridor
click map_cell_0_0     # corridor, rotation 0, at (0, 0)
wait_for cells 1
key z                  # rotate the palette: 90
click map_cell_1_0     # corridor, rotation 90, at (1, 0)
wait_for cells 2
key 4                  # tee
click map_cell_2_0     # tee, rotation 90, at (2, 0)
wait_for cells 3
key ctrl+z             # undo the tee
wait_for cells 2
click add_point_light  # a point light in the middle cell, (1, 0)
wait_for lights 1
sleep 2                # let the relight land for the screenshot
import -window root "$out/gui_editor.png"

key ctrl+s             # untitled: the save-as browser opens with the name field focused
wait_for browser_open True
xdotool type --delay 30 "$saved"
sleep 0.3
key Return
wait_for dirty False
[ -f "$saved" ] || fail "no file at $saved"
key ctrl+q
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then fail "the editor did not quit on Ctrl+Q"; fi
wait "$pid" || fail "the editor exited with $? (validation messages?)"
cp "$saved" "$out/gui_saved.json"

python3 - "$saved" <<'PY' || fail "saved level differs"
import json, sys
level = json.load(open(sys.argv[1]))
cells = sorted((c["x"], c["z"], c["module"], c.get("rotation", 0)) for c in level["cells"])
expected = [(0, 0, "corridor", 0), (1, 0, "corridor", 90)]
assert cells == expected, f"cells {cells} != {expected}"
lights = level["lights"]
assert len(lights) == 1, f"lights {lights}"
l = lights[0]
assert l["type"] == "point", l
assert all(abs(a - b) < 1e-9 for a, b in zip(l["position"], [6.0, 2.6, 2.0])), l["position"]
print("saved level ok:", cells, l["position"])
PY
echo "PASS (screenshot: $out/gui_editor.png)"
