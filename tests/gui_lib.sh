# Shared by the GUI tests (gui_test.sh, gui_autosave_test.sh): re-run the calling script under
# Xvfb, a private HOME, and helpers that read the UI map mrt-editor writes every frame (--ui-map)
# and drive it with xdotool. Source it with the script's own arguments:
#   source gui_lib.sh "$@"    (sets editor, out, work, ui; the caller sets log and pid)
# Exits 77 (ctest SKIP_RETURN_CODE) when xvfb-run, xdotool, import or python3 is missing.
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

# Screenshot, the editor's log ($log), exit 1.
fail() {
    echo "FAIL: $*"
    import -window root "$out/${failure_png:-gui_failure.png}" 2>/dev/null || true
    cat "$log"
    exit 1
}
# Value of a key of the UI map.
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
# Wait for the editor to write its first UI map.
wait_started() {
    for _ in $(seq 1 300); do [ -s "$ui" ] && break; sleep 0.1; done
    [ -s "$ui" ] || fail "the editor did not start"
}
