#!/usr/bin/env bash
# Reproduces assets/screenshots/module-magnet1-failure.png: a real screenshot of
# the Rerun viewer showing `maglev run scenarios/module-magnet1-failure.toml`
# with the blueprint the recording carries (gap plot, 3D view, current plot,
# event log).
#
# Documentation tool only, not part of the tests. Needs root for apt-get
# (Debian 12) and PyPI access for rerun-sdk; no GPU: the native viewer runs
# under Xvfb on Mesa's software Vulkan driver (lavapipe).
#
# Usage: bench/screenshot.sh            (from anywhere in the repo)
# Env:   SKIP_APT=1      don't apt-get install the X/Vulkan/image tools
#        WORK=/tmp/shot  scratch dir (recording, viewer state, raw PNG)
#        VENV=/tmp/rrvenv  venv for rerun-sdk
#        OUT=...         output PNG (default assets/screenshots/<scenario>.png)
#        SCENARIO=scenarios/module-magnet1-failure.toml
#        MAGLEV_ARGS="run $SCENARIO"  the maglev command that makes the
#                        recording (it gets --rrd FILE appended), e.g.
#                        MAGLEV_ARGS=certify OUT=assets/screenshots/certify.png
#                        Exit code 1 is accepted for `sweep` (it means "ran,
#                        but some cases disagree"; the recording is complete),
#                        any other failure stops the script.
#        MAGLEV_BIN=...  use this maglev binary and skip `cargo build --release`
#                        (default: build it, then $CARGO_TARGET_DIR/release/maglev)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

SCENARIO=${SCENARIO:-scenarios/module-magnet1-failure.toml}
NAME=$(basename "$SCENARIO" .toml)
MAGLEV_ARGS=${MAGLEV_ARGS:-run $SCENARIO}
OUT=${OUT:-$ROOT/assets/screenshots/$NAME.png}
WORK=${WORK:-/tmp/shot}
VENV=${VENV:-/tmp/rrvenv}
TARGET=${CARGO_TARGET_DIR:-$HOME/.cache/maglev-target}
SIZE=1600x1000           # logical points == pixels (Xvfb scale factor 1)
DISP=${DISP:-:77}        # private Xvfb display
# Not Rerun's default 9876: `maglev run --spawn/--connect` (and the tests)
# stream to 9876, and their data would land in this viewer (and vice versa).
PORT=${PORT:-9897}

# --- 1. tools --------------------------------------------------------------
if [[ -z ${SKIP_APT:-} ]]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    # xvfb + xdotool: a headless X server and a way to press keys in it;
    # mesa-vulkan-drivers: lavapipe (the GL backend lacks R32Float, so Vulkan);
    # the X/xkb/EGL libs are dlopen()ed by the viewer; imagemagick + pngquant
    # crop and shrink the PNG.
    apt-get install -y -q --no-install-recommends \
        python3-venv xvfb xdotool mesa-vulkan-drivers libvulkan1 \
        libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 \
        libxkbcommon0 libxkbcommon-x11-0 libegl1 libudev1 libdbus-1-3 \
        imagemagick pngquant
fi

# The viewer must match the SDK the project links (crates/maglev-rerun).
RERUN_VERSION=$(grep -A1 '^name = "rerun"$' Cargo.lock | sed -n 's/^version = "\(.*\)"$/\1/p')
[[ -n $RERUN_VERSION ]] || { echo "no rerun in Cargo.lock" >&2; exit 1; }
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
if [[ $("$VENV/bin/python" -c 'import importlib.metadata as m; print(m.version("rerun-sdk"))' 2>/dev/null) != "$RERUN_VERSION" ]]; then
    "$VENV/bin/pip" install -q "rerun-sdk==$RERUN_VERSION"
fi
RERUN=$VENV/bin/rerun

mkdir -p "$WORK" "$(dirname "$OUT")"
# Private viewer state and settings: nothing from ~/.local/share/rerun
# (remembered panel states, blueprints) leaks in, nothing leaks out.
export XDG_DATA_HOME=$WORK/xdg-data XDG_CONFIG_HOME=$WORK/xdg-config
export XDG_RUNTIME_DIR=$WORK/xdg-run
rm -rf "$XDG_DATA_HOME"; mkdir -p "$XDG_DATA_HOME" "$XDG_CONFIG_HOME" "$XDG_RUNTIME_DIR"
chmod 700 "$XDG_RUNTIME_DIR"
"$RERUN" analytics disable >/dev/null

# --- 2. the recording ------------------------------------------------------
if [[ -n ${MAGLEV_BIN:-} ]]; then
    MAGLEV=$MAGLEV_BIN
else
    # A no-op when the release binary is up to date.
    CARGO_TARGET_DIR=$TARGET cargo build --release --bin maglev
    MAGLEV=$TARGET/release/maglev
fi
rm -f "$WORK/run.rrd"
# `sweep` exits 1 when some cases disagree; the recording is still complete.
rc=0
# shellcheck disable=SC2086 # MAGLEV_ARGS is a word list on purpose
"$MAGLEV" $MAGLEV_ARGS --rrd "$WORK/run.rrd" >/dev/null || rc=$?
if ! { [[ $rc -eq 0 ]] || [[ $rc -eq 1 && ${MAGLEV_ARGS%% *} == sweep ]]; } || [[ ! -s $WORK/run.rrd ]]; then
    echo "maglev $MAGLEV_ARGS failed (exit $rc)" >&2
    exit 1
fi

# --- 3. viewer under Xvfb, screenshot --------------------------------------
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill -- "-$p" 2>/dev/null || kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# A previous Xvfb on the same display may still be shutting down.
for _ in $(seq 50); do [[ -e /tmp/.X${DISP#:}-lock ]] || break; sleep 0.2; done
setsid Xvfb "$DISP" -screen 0 "${SIZE}x24" -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
PIDS+=($!)
export DISPLAY=$DISP
for _ in $(seq 50); do xdotool getmouselocation >/dev/null 2>&1 && break; sleep 0.2; done

setsid "$RERUN" --port "$PORT" --window-size "$SIZE" --hide-welcome-screen \
    "$WORK/run.rrd" >"$WORK/viewer.log" 2>&1 &
PIDS+=($!)
WID=
for _ in $(seq 120); do
    WID=$(xdotool search --name '^Rerun' 2>/dev/null | head -1) && [[ -n $WID ]] && break
    sleep 0.5
done
[[ -n $WID ]] || { echo "viewer window never appeared; see $WORK/viewer.log" >&2; exit 1; }
sleep 8   # load the .rrd and draw a few frames (software rendering is slow)

# No window manager: give the window focus, click the empty top bar so egui
# takes keyboard input; End puts the time cursor at the end of the run so
# every trace is drawn in full. (The recording's blueprint already collapses
# the blueprint, selection and time panels.)
xdotool windowfocus --sync "$WID"
xdotool mousemove 700 12 click 1
sleep 0.5
xdotool key End
sleep 3

RAW=$WORK/raw.png
rm -f "$RAW"
"$VENV/bin/python" - "$PORT" "$RAW" <<'EOF'
import sys
from rerun.experimental import ViewerClient
ViewerClient.connect(f"rerun+http://127.0.0.1:{sys.argv[1]}/proxy").save_screenshot(sys.argv[2])
EOF
for _ in $(seq 60); do [[ -s $RAW ]] && break; sleep 0.5; done
[[ -s $RAW ]] || { echo "no screenshot; see $WORK/viewer.log" >&2; exit 1; }
sleep 1   # let the writer finish

# Drop the 29-px top bar (it only holds the logo and the viewer's
# "Software rasterizer" / "Docker" badges), then quantize to keep it small.
convert "$RAW" -gravity north -chop 0x29 +repage "$WORK/cropped.png"
pngquant --force --quality 70-95 --speed 1 --strip --output "$OUT" "$WORK/cropped.png"
echo "wrote $OUT ($(identify -format '%wx%h' "$OUT"), $(du -k "$OUT" | cut -f1) KiB)"
