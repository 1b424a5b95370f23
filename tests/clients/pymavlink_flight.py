"""A pymavlink client flies the vehicle through the station's MAVLink bridge.

Run by tests/pymavlink_client.rs: `python3 pymavlink_flight.py PORT`, with the station
listening on udpin:127.0.0.1:PORT with --mavlink-commands. Exit 0 and one line "ok ..."
when every step held; a message and exit 1 otherwise.
"""

import sys
import time

from pymavlink import mavutil

# The bridge's custom_mode numbers (gcs/src/bridge/modes.rs).
TRACKING, LANDING, GROUND = 23, 9, 100


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def wait_mode(m, modes, timeout):
    end = time.time() + timeout
    while time.time() < end:
        hb = m.recv_match(type="HEARTBEAT", blocking=True, timeout=1)
        if hb is not None and hb.custom_mode in modes:
            return hb
    return None


def wait_landed(m, timeout):
    """EXTENDED_SYS_STATE saying ON_GROUND and a heartbeat of Ground, disarmed: landed.
    LANDING is still the descent."""
    end = time.time() + timeout
    on_ground = disarmed = False
    while time.time() < end and not (on_ground and disarmed):
        msg = m.recv_match(type=["EXTENDED_SYS_STATE", "HEARTBEAT"], blocking=True, timeout=1)
        if msg is None:
            continue
        if msg.get_type() == "EXTENDED_SYS_STATE":
            on_ground = msg.landed_state == mavutil.mavlink.MAV_LANDED_STATE_ON_GROUND
        elif msg.custom_mode == GROUND:
            disarmed = not msg.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    return on_ground and disarmed


def command(m, cmd, p1=0.0):
    m.mav.command_long_send(1, 1, cmd, 0, p1, 0, 0, 0, 0, 0, 0)
    ack = m.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
    if ack is None or ack.command != cmd:
        fail("no COMMAND_ACK for %d" % cmd)
    return ack.result


port = int(sys.argv[1])
m = mavutil.mavlink_connection("udpout:127.0.0.1:%d" % port, source_system=255)
# udpin answers whoever spoke last: say hello as a ground station does, once a second
# until the station (perhaps still starting) answers.
hb = None
for _ in range(10):
    m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    hb = m.recv_match(type="HEARTBEAT", blocking=True, timeout=1)
    if hb is not None:
        break
if hb is None:
    fail("no HEARTBEAT")
if hb.type != mavutil.mavlink.MAV_TYPE_HEXAROTOR or hb.autopilot != mavutil.mavlink.MAV_AUTOPILOT_GENERIC:
    fail("HEARTBEAT type %d autopilot %d" % (hb.type, hb.autopilot))
att = m.recv_match(type="ATTITUDE", blocking=True, timeout=3)
if att is None:
    fail("no ATTITUDE")
time.sleep(1.0)
if command(m, mavutil.mavlink.MAV_CMD_NAV_TAKEOFF) != mavutil.mavlink.MAV_RESULT_ACCEPTED:
    fail("take-off not accepted")
if wait_mode(m, [TRACKING], 10) is None:
    fail("never reached Tracking")
pos = m.recv_match(type="LOCAL_POSITION_NED", blocking=True, timeout=3)
if pos is None:
    fail("no LOCAL_POSITION_NED while tracking")
# The height: Tracking begins low in the climb; within 6 s the ultrasonic reads the 1 m
# hold's range (1 m plus its 0.27 m mount, less the hover hold test's 0.16 m worst error).
height = None
end = time.time() + 6
while time.time() < end:
    d = m.recv_match(type="DISTANCE_SENSOR", blocking=True, timeout=1)
    if d is not None and d.current_distance != 65535:
        height = d.current_distance / 100.0
        if 1.11 <= height < 3.0:
            break
if height is None or not 1.11 <= height < 3.0:
    fail("the ultrasonic never read the 1 m hold: last %s m" % height)
if command(m, mavutil.mavlink.MAV_CMD_NAV_LAND) != mavutil.mavlink.MAV_RESULT_ACCEPTED:
    fail("land not accepted")
if wait_mode(m, [LANDING, GROUND], 5) is None:
    fail("never started landing")
if not wait_landed(m, 20):
    fail("never landed: no ON_GROUND and disarmed Ground")
print("ok: heartbeat, attitude, take-off accepted, Tracking, position z %.2f m, range %.2f m, landed" % (pos.z, height))
