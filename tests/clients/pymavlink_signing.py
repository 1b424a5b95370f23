"""MAVLink 2 signing through the station's bridge, with pymavlink's signing as the client.

Run by tests/mavlink_signing.rs: `python3 pymavlink_signing.py PORT PASSPHRASE`, with the
station listening on udpin:127.0.0.1:PORT, --mavlink-commands and
--mavlink-signing-key FILE whose first line is PASSPHRASE. Exit 0 and a last line
"ok: ..." when every step held; "FAIL: ..." and exit 1 otherwise.

Steps: an unsigned client, one with the wrong key and one whose timestamps are five
minutes old each send a heartbeat and a take-off: nothing answers them. A client with
the key is answered; everything it receives verifies; a signed request is answered
once and the same frame replayed is not; a signed take-off flies and a signed land
lands.
"""

import hashlib
import os
import sys
import time

# Signing is MAVLink 2's; pymavlink speaks 1 unless told before it is imported.
os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

TRACKING, GROUND = 23, 100
# pymavlink's signing timestamps: units of 10 us since 1 January 2015.
EPOCH_2015 = 1420070400


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def say(msg):
    print(msg, flush=True)


def now_stamp():
    return int((time.time() - EPOCH_2015) * 100000)


def client(port, key=None, timestamp=None, source_system=255):
    m = mavutil.mavlink_connection(
        "udpout:127.0.0.1:%d" % port, source_system=source_system, source_component=190
    )
    if key is not None:
        m.setup_signing(key, sign_outgoing=True, initial_timestamp=timestamp, link_id=1)
    return m


def hello_and_takeoff(m):
    for _ in range(3):
        m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 1)
        time.sleep(0.3)


def silent_for(m, seconds):
    """True if nothing at all arrives within `seconds`."""
    return m.recv_match(blocking=True, timeout=seconds) is None


def command(m, cmd, p1=0.0, p2=0.0, timeout=3):
    m.mav.command_long_send(1, 1, cmd, 0, p1, p2, 0, 0, 0, 0, 0)
    end = time.time() + timeout
    while time.time() < end:
        ack = m.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.5)
        if ack is not None and ack.command == cmd:
            return ack.result
    fail("no COMMAND_ACK for %d" % cmd)


def wait_mode(m, mode, timeout):
    end = time.time() + timeout
    while time.time() < end:
        hb = m.recv_match(type="HEARTBEAT", blocking=True, timeout=1)
        if hb is not None and hb.custom_mode == mode:
            return True
    return False


port = int(sys.argv[1])
key = hashlib.sha256(sys.argv[2].encode("utf-8")).digest()
wrong = hashlib.sha256(b"not the passphrase").digest()

# The station starts: wait until a signed client is answered at all.
good = client(port, key)
hb = None
for _ in range(15):
    good.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    hb = good.recv_match(type="HEARTBEAT", blocking=True, timeout=1)
    if hb is not None:
        break
if hb is None:
    fail("a signed client gets no HEARTBEAT")
say("signed client: HEARTBEAT custom_mode %d" % hb.custom_mode)
good.close()

for name, c in [
    ("unsigned", client(port, None, source_system=201)),
    ("wrong key", client(port, wrong, source_system=202)),
    ("stale timestamp (5 min old)", client(port, key, now_stamp() - 5 * 60 * 100000, source_system=203)),
]:
    hello_and_takeoff(c)
    if not silent_for(c, 2.0):
        fail("%s client was answered" % name)
    say("%s client: heartbeat and take-off sent, nothing answered" % name)
    c.close()

good = client(port, key)
good.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
hb = good.recv_match(type="HEARTBEAT", blocking=True, timeout=3)
if hb is None or hb.custom_mode != GROUND:
    fail("after the strangers the vehicle is not on the ground: %s" % hb)

# A signed request once, then its very bytes again: answered once.
msg = good.mav.command_long_encode(1, 1, mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
good.mav.send(msg)
frame = bytes(msg.get_msgbuf())
if frame[2] & 0x01 == 0:
    fail("pymavlink did not sign the request")
acks = 0
end = time.time() + 1.5
while time.time() < end:
    a = good.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.3)
    if a is not None and a.command == mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE:
        acks += 1
if acks != 1:
    fail("signed request answered %d times" % acks)
good.write(frame)
end = time.time() + 1.5
while time.time() < end:
    a = good.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.3)
    if a is not None and a.command == mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE:
        fail("a replayed frame was answered")
say("signed request: answered once; the same frame replayed: dropped")

result = command(good, mavutil.mavlink.MAV_CMD_NAV_TAKEOFF)
if result != mavutil.mavlink.MAV_RESULT_ACCEPTED:
    fail("signed take-off not accepted: %d" % result)
if not wait_mode(good, TRACKING, 10):
    fail("signed take-off never reached Tracking")
say("signed take-off: ACCEPTED, Tracking")
if command(good, mavutil.mavlink.MAV_CMD_NAV_LAND) != mavutil.mavlink.MAV_RESULT_ACCEPTED:
    fail("signed land not accepted")
if not wait_mode(good, GROUND, 20):
    fail("signed land never reached Ground")
say("signed land: ACCEPTED, Ground")

s = good.mav.signing
if s.goodsig_count == 0 or s.badsig_count != 0 or s.reject_count != 0 or s.unsigned_count != 0:
    fail(
        "what the station sent: %d good, %d bad signatures, %d rejected, %d unsigned"
        % (s.goodsig_count, s.badsig_count, s.reject_count, s.unsigned_count)
    )
say("received: %d frames, every one signed with the key" % s.goodsig_count)
print("ok: unsigned, wrong key, stale and replayed dropped; signed commands flew; %d signed frames verified" % s.goodsig_count)
