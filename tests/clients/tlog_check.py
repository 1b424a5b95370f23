"""A station .tlog read back by pymavlink, as mavlogdump and MAVExplorer read one.

Run by tests/tlog_export.rs: `python3 tlog_check.py OUT.tlog OUT.csv START_US END_US`,
the .tlog and the CSV exported from the same recording, and the wall-clock window the
session ran in. Checks: the message types the bridge sends; HEARTBEAT at 1 Hz and
ATTITUDE at the rate the CSV has new estimates; wall-clock timestamps in order inside
the window; ATTITUDE and SCALED_IMU equal to the CSV's values at the same vehicle time.
Exit 0 with a last line "ok: ..."; "FAIL: ..." and exit 1 otherwise.
"""

import csv
import math
import os
import sys
from collections import Counter

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


tlog, csv_path, start_us, end_us = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])

m = mavutil.mavlink_connection(tlog, dialect="common")
msgs = []
while True:
    msg = m.recv_match()
    if msg is None:
        break
    if msg.get_type() == "BAD_DATA":
        fail("BAD_DATA in the log: %s" % msg)
    msgs.append(msg)
if not msgs:
    fail("no messages")
types = Counter(x.get_type() for x in msgs)
print("types: " + ", ".join("%s %d" % kv for kv in sorted(types.items())))
for want in ["HEARTBEAT", "ATTITUDE", "SCALED_IMU", "SYS_STATUS", "BATTERY_STATUS",
             "SERVO_OUTPUT_RAW", "EXTENDED_SYS_STATE", "STATUSTEXT"]:
    if types[want] == 0:
        fail("no %s" % want)
# CURRENT_MODE (436) is newer than some pymavlink releases' common.xml, which then
# name it UNKNOWN_436.
if types["CURRENT_MODE"] + types["UNKNOWN_436"] == 0:
    fail("no CURRENT_MODE")

stamps = [x._timestamp for x in msgs]
if any(b < a for a, b in zip(stamps, stamps[1:])):
    fail("timestamps out of order")
span = stamps[-1] - stamps[0]
# The window the session ran in (the monitor's start to its end), a second's slack.
if stamps[0] < start_us / 1e6 - 1 or stamps[-1] > end_us / 1e6 + 1:
    fail("timestamps %.3f … %.3f outside the session %.3f … %.3f"
         % (stamps[0], stamps[-1], start_us / 1e6, end_us / 1e6))
hb = [x._timestamp for x in msgs if x.get_type() == "HEARTBEAT"]
gaps = sorted(b - a for a, b in zip(hb, hb[1:]))
hb_rate = (len(hb) - 1) / (hb[-1] - hb[0])
print("span %.1f s, %s … %s; HEARTBEAT %.2f Hz, gaps %.3f … %.3f s"
      % (span, stamps[0], stamps[-1], hb_rate, gaps[0], gaps[-1]))
if not 0.9 <= hb_rate <= 1.1 or gaps[0] < 0.9 or gaps[-1] > 1.1 or len(hb) < span - 2:
    fail("HEARTBEAT at %.2f Hz, gaps %s, %d in %.1f s" % (hb_rate, gaps, len(hb), span))

rows = list(csv.DictReader(open(csv_path)))
col = lambda prefix: next(k for k in rows[0] if k.startswith(prefix))
clock, roll, pitch, ax = col("clock"), col("est_roll"), col("est_pitch"), col("accel_x")
by_ms = {}
for r in rows:
    if r[clock]:
        by_ms[round(float(r[clock]) * 1000)] = r
# New estimates in the CSV: ATTITUDE goes out once per new `ex` sample.
csv_rate = len(rows) / (float(rows[-1]["t_s"]) - float(rows[0]["t_s"]))
att_rate = types["ATTITUDE"] / span
print("ATTITUDE %.1f Hz; CSV cycles %.1f Hz" % (att_rate, csv_rate))
if not 0.8 * csv_rate <= att_rate <= 1.2 * csv_rate:
    fail("ATTITUDE at %.1f Hz against %.1f Hz of cycles" % (att_rate, csv_rate))

compared = 0
for x in msgs:
    t = x.get_type()
    if t not in ("ATTITUDE", "SCALED_IMU"):
        continue
    r = by_ms.get(x.time_boot_ms)
    if r is None:
        continue
    if t == "ATTITUDE":
        pairs = [(x.roll, math.radians(float(r[roll])), 1e-6), (x.pitch, math.radians(float(r[pitch])), 1e-6)]
    else:
        pairs = [(x.xacc, round(float(r[ax]) * 1000), 0)]
    for got, want, tol in pairs:
        if abs(got - want) > tol:
            fail("%s at %d ms: %r against the CSV's %r" % (t, x.time_boot_ms, got, want))
    compared += 1
if compared < 0.8 * (types["ATTITUDE"] + types["SCALED_IMU"]):
    fail("only %d of %d messages found their CSV row" % (compared, types["ATTITUDE"] + types["SCALED_IMU"]))
print("ok: %d messages, %d types, %d compared with the CSV, HEARTBEAT %.2f Hz" % (len(msgs), len(types), compared, hb_rate))
