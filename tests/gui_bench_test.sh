#!/bin/bash
# The editor's benchmark mode in a window (under Xvfb) and offscreen (no display): each prints
# the GI, render and frame lines with numbers, and the window run its UI line; both exit 0.
# Usage: gui_bench_test.sh MRT_EDITOR LEVEL
set -u
editor="$1"
level="$2"
if ! command -v xvfb-run >/dev/null; then
    echo "SKIP: xvfb-run is not installed"
    exit 77
fi
check() { # name, output
    echo "$2"
    for line in "GI (" "render       median" "frame        median"; do
        grep -qF "$line" <<<"$2" || { echo "FAIL ($1): no '$line' line"; exit 1; }
    done
    grep -Eq 'frame +median +[0-9]+\.[0-9]+ ms .* -> [0-9]+\.[0-9] fps' <<<"$2" ||
        { echo "FAIL ($1): the frame line has no time and fps"; exit 1; }
}
window=$(xvfb-run -a -s "-screen 0 1280x720x24" "$editor" "$level" --width 640 --height 360 \
    --bench-frames 5 --bench-async 2>&1) || { echo "$window"; echo "FAIL: window bench exited $?"; exit 1; }
check window "$window"
grep -qF "bench window:" <<<"$window" || { echo "FAIL: not the window path"; exit 1; }
grep -Eq 'UI \(ImGui, input\) +median +[0-9]' <<<"$window" || { echo "FAIL: no UI line"; exit 1; }
offscreen=$(env -u DISPLAY -u WAYLAND_DISPLAY "$editor" "$level" --width 640 --height 360 \
    --bench-frames 5 2>&1) || { echo "$offscreen"; echo "FAIL: offscreen bench exited $?"; exit 1; }
check offscreen "$offscreen"
grep -qF "bench offscreen (no display):" <<<"$offscreen" || { echo "FAIL: not the offscreen path"; exit 1; }
echo "PASS"
