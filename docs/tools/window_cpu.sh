#!/bin/bash
# The window's CPU under Xvfb with software rendering (docs/PERFORMANCE.md, issue 12):
# start the station on the embedded simulator in a fresh HOME, click Take off at
# (CLICK_X, CLICK_Y) (170 75 in the default layout), then read the process's and each
# thread's CPU over 30 s. Needs xvfb, xdotool, imagemagick, bc. The recording it leaves
# in /tmp/meas-LABEL/data/recordings gives the heartbeat rate:
#   cargo run -p hexa-gcs --example uplink_timing -- /tmp/meas-LABEL/data/recordings/*.hexarec Hb
# usage: window_cpu.sh BIN LABEL CLICK_X CLICK_Y [extra hexa-gcs args, e.g. --diag-history 3600]
# TAB="X Y" clicks a tab header after take-off (measure that tab); the frames/s the window
# drew are the station's own log lines ("window: N frames/s", every 10 s).
set -u
BIN=$1; LABEL=$2; CX=$3; CY=$4; shift 4
D=/tmp/meas-$LABEL; rm -rf $D; mkdir -p $D/home
export DISPLAY=:99 HOME=$D/home HEXA_GCS_DATA_DIR=$D/data
pgrep -f "Xvfb :99" >/dev/null || { Xvfb :99 -screen 0 1600x1000x24 >/dev/null 2>&1 & sleep 2; }
RUST_LOG=${RUST_LOG:-warn,hexa_gcs::draw_budget=debug,hexa_gcs::app=info} $BIN "$@" > $D/out.log 2>&1 & PID=$!
sleep 12
# Xvfb runs no window manager: give the window the keyboard focus, as an operator's
# click would (unfocused, the station redraws at 10 Hz at most).
xdotool search --sync --name "Hexa GCS" windowfocus 2>/dev/null
import -window root $D/ground.png
# Take off: click the button at (CX, CY).
xdotool mousemove $CX $CY click 1
sleep 8
if [ -n "${TAB:-}" ]; then xdotool mousemove $TAB click 1; sleep 4; fi
import -window root $D/flying.png
ticks() { awk '{print $14+$15}' /proc/$PID/stat; }
declare -A T0
for t in /proc/$PID/task/*; do T0[$t]=$(awk '{print $14+$15}' $t/stat); done
a=$(ticks); sleep 30; b=$(ticks)
HZ=$(getconf CLK_TCK)
echo "$LABEL: process $(echo "scale=3; ($b-$a)/$HZ/30" | bc) cores over 30 s"
for t in /proc/$PID/task/*; do
  n=$(cat $t/comm); now=$(awk '{print $14+$15}' $t/stat); d=$(( now - ${T0[$t]:-0} ))
  [ $d -gt 30 ] && echo "  thread $n: $(echo "scale=3; $d/$HZ/30" | bc) cores"
done
import -window root $D/end.png
grep -h "renderer" $D/out.log | head -3
grep -h "window: " $D/out.log | tail -3
kill $PID; sleep 2
ls $D/data/recordings/
