"""MAVProxy, typed into as a person would, flies the vehicle through the station's bridge.

`python3 mavproxy_session.py PORT`, with the station listening on udpin:127.0.0.1:PORT
with --mavlink-commands. MAVProxy (1.8.x, `pip install mavproxy pexpect`) runs on a
pseudo-terminal with `--master=udpout:127.0.0.1:PORT`: it greets the station with a
HEARTBEAT, so the station learns where to answer. HOME, the working directory and
--state-basedir are a temporary directory, removed at the end: no ~/.mavinit.scr, no
~/.pymavlink/custom_mode_map.json, no logs left behind.

The session: wait for "online system 1", `status HEARTBEAT` (a hexarotor, generic
autopilot, custom modes), the parameters MAVProxy downloads by itself, then
`param fetch` (all 18), `param show ATT_ROLL_P`, `param set ATT_ROLL_P <new>` and
`param show` until it reads back, `arm throttle` (ACCEPTED, ARMED), `takeoff 1`
(ACCEPTED, then Tracking, which MAVProxy names FOLLOW, ArduCopter's mode 23),
`mode LAND` (ACCEPTED, prompt LAND>) and the vehicle disarming on touchdown (DISARMED).
Every line MAVProxy prints is echoed here as it comes ("mavproxy| ..."), what is typed
as "typed> ...". Exit 0 and a last line "ok: ..." when every step held; "FAIL: ..." and
exit 1 otherwise. MAVProxy is killed on every way out.
"""

import atexit
import importlib.metadata
import os
import re
import shutil
import signal
import sys
import tempfile
import time

import pexpect

PARAM_COUNT = 18
MAV_TYPE_HEXAROTOR = 13
MAV_AUTOPILOT_GENERIC = 0
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1

# Escape sequences and stray control characters a terminal program may write.
NOISE = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b[()][A-Za-z0-9]|[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")


class Session:
    """MAVProxy on a pty: everything it printed, and a cursor past what was waited for."""

    def __init__(self, child):
        self.child = child
        self.text = ""  # all output, \r and escapes removed
        self.cursor = 0  # waits look from here on
        self.line = ""  # the incomplete last line, not printed yet

    def _feed(self, chunk):
        chunk = NOISE.sub("", chunk.replace("\r", ""))
        self.text += chunk
        self.line += chunk
        *done, self.line = self.line.split("\n")
        for line in done:
            if line.strip() and not re.fullmatch(r"\S+> ?", line.strip() + " "):
                print("mavproxy| " + line.rstrip(), flush=True)

    def pump(self, seconds):
        """Read what MAVProxy prints for `seconds` (at least one read)."""
        end = time.time() + seconds
        while True:
            left = end - time.time()
            try:
                self._feed(self.child.read_nonblocking(size=4096, timeout=max(0.05, min(left, 0.2))))
            except pexpect.TIMEOUT:
                pass
            except pexpect.EOF:
                fail("MAVProxy exited (status %s)" % self.child.exitstatus)
            if time.time() >= end:
                return

    def wait(self, pattern, seconds, what):
        """The first match of `pattern` after the cursor, within `seconds`; FAIL otherwise."""
        rx = re.compile(pattern)
        end = time.time() + seconds
        while True:
            m = rx.search(self.text, self.cursor)
            if m is not None:
                self.cursor = m.end()
                return m
            if time.time() >= end:
                if self.line.strip():
                    print("mavproxy| " + self.line.rstrip() + "   (no newline yet)")
                fail("%s: not within %.0f s (waited for /%s/)" % (what, seconds, pattern))
            self.pump(min(0.2, max(0.0, end - time.time())))

    def type(self, line):
        """Type a line as a person would, after a short pause."""
        self.pump(0.5)
        print("typed> " + line, flush=True)
        self.cursor = len(self.text)  # answers come after the typing
        self.child.sendline(line)


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def param_value(s, name, seconds):
    # `param show` prints "%-16.16s %s": the name padded to 16, a space, the value. The
    # echo of what was typed has one space, so two or more mark the answer.
    m = s.wait(r"%s {2,}([-+0-9.eE]+|nan|inf)" % name, seconds, "param show %s" % name)
    return float(m.group(1))


def main():
    if len(sys.argv) != 2:
        print("usage: python3 mavproxy_session.py PORT")
        sys.exit(2)
    port = int(sys.argv[1])
    version = importlib.metadata.version("mavproxy")
    tmp = tempfile.mkdtemp(prefix="hexa-mavproxy-")
    atexit.register(shutil.rmtree, tmp, True)
    env = dict(os.environ, HOME=tmp, TERM="dumb")
    env.pop("PYTHONSTARTUP", None)
    args = ["-m", "MAVProxy.mavproxy", "--master=udpout:127.0.0.1:%d" % port, "--state-basedir=" + tmp]
    print("MAVProxy %s: %s %s" % (version, os.path.basename(sys.executable), " ".join(args)), flush=True)
    child = pexpect.spawn(sys.executable, args, env=env, cwd=tmp, encoding="utf-8",
                          codec_errors="replace", dimensions=(50, 200))

    def stop():
        if child.isalive():
            child.terminate(force=True)  # SIGHUP, SIGINT, then SIGKILL
        if child.isalive():
            child.kill(signal.SIGKILL)
        child.close(force=True)

    atexit.register(stop)  # runs before the directory goes (registered after it)
    # A test harness ending this script: still through atexit.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
    signal.signal(signal.SIGHUP, lambda *_: sys.exit(1))
    s = Session(child)

    # The vehicle comes online: MAVProxy has heard system 1's HEARTBEAT.
    s.wait(r"Detected vehicle 1:1 on link", 30, "no HEARTBEAT from vehicle 1:1")
    s.wait(r"online system 1\b", 10, "MAVProxy never took system 1 as its vehicle")
    s.type("status HEARTBEAT")
    m = s.wait(r"HEARTBEAT \{type : (\d+), autopilot : (\d+), base_mode : (\d+), custom_mode : (\d+)", 5,
               "status HEARTBEAT")
    mav_type, autopilot, base_mode, custom_mode = (int(g) for g in m.groups())
    if mav_type != MAV_TYPE_HEXAROTOR or autopilot != MAV_AUTOPILOT_GENERIC:
        fail("HEARTBEAT type %d autopilot %d, not a hexarotor with a generic autopilot" % (mav_type, autopilot))
    if not base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        fail("HEARTBEAT base_mode %d without CUSTOM_MODE_ENABLED: MAVProxy shows no mode names" % base_mode)

    # MAVProxy downloads the parameters by itself (trying MAVLink FTP first, then
    # PARAM_REQUEST_LIST); a person waits for that, then asks again.
    s.cursor = 0
    m = s.wait(r"Received (\d+) parameters", 45, "MAVProxy's own parameter download")
    if int(m.group(1)) != PARAM_COUNT:
        fail("MAVProxy received %s parameters, not %d" % (m.group(1), PARAM_COUNT))
    s.type("param fetch")
    s.wait(r"Requested parameter list", 5, "param fetch")
    m = s.wait(r"Received (\d+) parameters", 20, "param fetch: all parameters")
    if int(m.group(1)) != PARAM_COUNT:
        fail("param fetch: %s parameters, not %d" % (m.group(1), PARAM_COUNT))

    s.type("param show ATT_ROLL_P")
    old = param_value(s, "ATT_ROLL_P", 5)
    # A small change (the gains have 0.001 steps), so the flight after it is the same flight.
    new = round(old + 0.01, 3)
    s.type("param set ATT_ROLL_P %s" % new)
    # MAVProxy says nothing when a set is confirmed (and "Failed to set ..." when, after
    # three tries a second apart, it is not): `param show` tells, once PARAM_VALUE came.
    end = time.time() + 12
    got = old
    while abs(got - new) > 1e-4:
        if "Failed to set ATT_ROLL_P" in s.text:
            fail("param set ATT_ROLL_P %s: MAVProxy gave up (%s)" % (new, s.text.rsplit("Failed to set", 1)[1].split("\n")[0].strip()))
        if time.time() > end:
            fail("param set ATT_ROLL_P %s: param show still says %s" % (new, got))
        s.pump(1.0)
        s.type("param show ATT_ROLL_P")
        got = param_value(s, "ATT_ROLL_P", 5)

    # Arm, as ArduPilot users do; the vehicle disarms by itself 10 s later without a take-off.
    s.type("arm throttle")
    m = s.wait(r"Got COMMAND_ACK: COMPONENT_ARM_DISARM: (\w+)", 5, "arm throttle: COMMAND_ACK")
    if m.group(1) != "ACCEPTED":
        fail("arm throttle: COMPONENT_ARM_DISARM %s" % m.group(1))
    s.wait(r"(?<!DIS)ARMED", 5, "arm throttle: HEARTBEAT armed (ARMED)")

    s.type("takeoff 1")
    m = s.wait(r"Got COMMAND_ACK: NAV_TAKEOFF: (\w+)", 5, "takeoff 1: COMMAND_ACK")
    if m.group(1) != "ACCEPTED":
        fail("takeoff 1: NAV_TAKEOFF %s" % m.group(1))
    # Preflight (custom mode 101, "Mode(101)") and then Tracking (23, FOLLOW): the prompt
    # changes at the first HEARTBEAT in the new mode.
    s.wait(r"FOLLOW> |Mode FOLLOW", 20, "takeoff 1: Tracking (custom mode 23, FOLLOW)")
    s.pump(2.0)

    s.type("mode LAND")
    m = s.wait(r"Got COMMAND_ACK: DO_SET_MODE: (\w+)", 5, "mode LAND: COMMAND_ACK")
    if m.group(1) != "ACCEPTED":
        fail("mode LAND: DO_SET_MODE %s" % m.group(1))
    s.wait(r"LAND> |Mode LAND", 10, "mode LAND: Landing (custom mode 9, LAND)")
    s.wait(r"DISARMED", 60, "touchdown: HEARTBEAT disarmed (DISARMED)")
    s.pump(0.5)

    print("ok: MAVProxy %s: online, hexarotor/generic, %d parameters, ATT_ROLL_P %.3f -> %.3f, "
          "arm ACCEPTED + ARMED, takeoff ACCEPTED + FOLLOW, mode LAND ACCEPTED + LAND, DISARMED"
          % (version, PARAM_COUNT, old, got), flush=True)
    sys.exit(0)


if __name__ == "__main__":
    main()
