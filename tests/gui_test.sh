#!/usr/bin/env bash
# GUI test of mrt-editor under Xvfb, driven by real key presses and clicks (xdotool):
# start on an empty level, place and rotate modules, add a light, undo once, save with Ctrl+S
# to a given path, quit; then check the saved file holds exactly the expected cells and light.
# A screenshot is kept in OUTPUT_DIR. Exit 77 (ctest SKIP_RETURN_CODE) when xvfb-run or xdotool
# is missing.
#   gui_test.sh MRT_EDITOR OUTPUT_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/gui_lib.sh" "$@"
log="$out/editor.log"
saved="$work/saved level.json"
"$editor" --validation --ui-map "$ui" >"$log" 2>&1 &
pid=$!
cleanup() { kill "$pid" 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT

wait_started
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
