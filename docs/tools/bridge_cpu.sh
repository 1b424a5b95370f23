#!/usr/bin/env bash
# CPU of `hexa-gcs monitor` on a simulated vehicle at full telemetry, without and with
# one MAVLink endpoint (a UDP client receiving everything), and with the endpoint but
# the core stepped on its grid only (HEXA_CORE_PACING=grid: the station before it was
# woken by the link), alternating runs so all see the same machine. Prints cores used
# by the station per run.
#
#   cargo build --release -p hexa-gcs -p hexa-sim --bins
#   docs/tools/bridge_cpu.sh [SECONDS_PER_RUN] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
SECS=${1:-20}
ROUNDS=${2:-3}
BIN=target/release
TICK=$(getconf CLK_TCK)

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

run() { # $1 = label, rest = extra monitor flags
    local label=$1; shift
    "$BIN/hexa-sim" pty --seed 3 > /tmp/bridge_cpu_pty.txt 2>/dev/null &
    local sim=$!
    sleep 0.5
    local pty; pty=$(sed -n 's/^PTY //p' /tmp/bridge_cpu_pty.txt | head -1)
    python3 -c '
import socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 14550)); s.settimeout(0.5)
end = time.time() + float(sys.argv[1]); n = 0
while time.time() < end:
    try: s.recv(4096); n += 1
    except socket.timeout: pass
print(n)' $((SECS + 4)) > /tmp/bridge_cpu_client.txt &
    local client=$!
    HEXA_GCS_DATA_DIR=/tmp/bridge_cpu_data "$BIN/hexa-gcs" monitor --port "$pty" --no-record "$@" > /dev/null 2>&1 &
    local gcs=$!
    sleep 2
    local a; a=$(cpu_ticks $gcs)
    sleep "$SECS"
    local b; b=$(cpu_ticks $gcs)
    kill $gcs $sim 2>/dev/null; wait $gcs $sim 2>/dev/null || true
    wait $client || true
    echo "$label: $(echo "scale=4; ($b - $a) / $TICK / $SECS" | bc) cores, client datagrams $(cat /tmp/bridge_cpu_client.txt)"
}

for _ in $(seq "$ROUNDS"); do
    run "without bridge"
    run "with udpout   " --mavlink udpout:127.0.0.1:14550
    # The core on its 5 ms grid only, as before issue 31 (not woken by the link).
    HEXA_CORE_PACING=grid run "udpout, grid  " --mavlink udpout:127.0.0.1:14550
done
