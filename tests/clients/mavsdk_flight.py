"""MAVSDK, a client the project did not write, flies the vehicle through the station's
MAVLink bridge.

`python3 mavsdk_flight.py PORT`, with the station sending to udpout:127.0.0.1:PORT
(with --mavlink-commands): MAVSDK listens on udpin://127.0.0.1:PORT. One line per step
as it goes; the last one "ok: ..." and exit 0 when every step held, "FAIL: ..." and
exit 1 otherwise.

Needs `pip install mavsdk` 4 or later: the native binding, which runs the MAVSDK C++
library in this process (no mavsdk_server, no gRPC). Its own log goes to stderr.
Generic autopilot: MAVSDK changes no mode before arming or taking off, takes off with
NAV_TAKEOFF param7 = 2 m (its local default) and derives armed from HEARTBEAT
SAFETY_ARMED, in_air and landed_state from EXTENDED_SYS_STATE.
"""

import asyncio
import math
import os
import sys
import threading
import time

# Seconds in the air before the landing.
HOVER_S = 4.0

OVERALL_S = 90.0
PARAM = "ATT_ROLL_P"
# The vehicle keeps gains at 0.001: MAVSDK compares the PARAM_VALUE echo with the value
# it set exactly (as float32), so the new value must lie on that grid.
PARAM_STEP = 0.25

T0 = time.monotonic()


def say(line):
    print(line, flush=True)


def hard_exit(code):
    sys.stdout.flush()
    sys.stderr.flush()
    # The library's threads (and any call still blocked in one) end with the process.
    os._exit(code)


class Fail(Exception):
    pass


def since(t):
    return "%.1f s" % (time.monotonic() - t)


try:
    import mavsdk
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.action import ActionAsync
    from mavsdk.asyncio.plugins.info import InfoAsync
    from mavsdk.asyncio.plugins.param import ParamAsync
    from mavsdk.asyncio.plugins.telemetry import LandedState, TelemetryAsync
except ImportError as e:
    say("FAIL: mavsdk 4 or later (the native binding, mavsdk.asyncio) is needed: %s" % e)
    hard_exit(1)


async def step(what, coro, timeout):
    """Await one MAVSDK call; its error or a timeout is the step's failure."""
    try:
        return await asyncio.wait_for(coro, timeout)
    except asyncio.TimeoutError:
        raise Fail("%s: no answer in %.0f s" % (what, timeout))
    except mavsdk.MavsdkError as e:
        raise Fail("%s: %s" % (what, e))


async def first(what, gen, timeout, accept=lambda v: True):
    """The first value of a subscription that `accept`s, within `timeout`."""
    end = time.monotonic() + timeout
    last = None
    try:
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise asyncio.TimeoutError
            last = await asyncio.wait_for(gen.__anext__(), left)
            if accept(last):
                return last
    except asyncio.TimeoutError:
        got = "" if last is None else " (last %s)" % last
        raise Fail("%s: none in %.0f s%s" % (what, timeout, got))
    finally:
        await gen.aclose()


async def until(what, get, want, timeout):
    """Poll a telemetry value (MAVSDK's latest) until `want` holds."""
    end = time.monotonic() + timeout
    v = None
    while time.monotonic() < end:
        v = await get()
        if want(v):
            return v
        await asyncio.sleep(0.1)
    raise Fail("%s: not within %.0f s (last %r)" % (what, timeout, v))


async def get_param(param, what, timeout):
    """get_param_float, again while the vehicle has not reported its gains (each try
    is MAVSDK's own: PARAM_REQUEST_READ by name, 6 sends 0.5 s apart)."""
    end = time.monotonic() + timeout
    err = None
    while time.monotonic() < end:
        try:
            return await asyncio.wait_for(param.get_param_float(PARAM), 10)
        except (mavsdk.MavsdkError, asyncio.TimeoutError) as e:
            err = e
            await asyncio.sleep(0.5)
    raise Fail("%s: get_param_float(%s): %s" % (what, PARAM, err or "timeout"))


async def set_param(param, value, what):
    try:
        await asyncio.wait_for(param.set_param_float(PARAM, value), 10)
    except (mavsdk.MavsdkError, asyncio.TimeoutError) as e:
        # Say what the vehicle holds now: a late echo and a wrong one differ.
        try:
            now = "%.4f" % await asyncio.wait_for(param.get_param_float(PARAM), 5)
        except (mavsdk.MavsdkError, asyncio.TimeoutError):
            now = "unknown"
        raise Fail(
            "%s: set_param_float(%s, %.3f): %s (value now %s)"
            % (what, PARAM, value, e or "timeout", now)
        )


async def fly(port):
    config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    sdk = Mavsdk(config)
    url = "udpin://127.0.0.1:%d" % port
    await step("connect", sdk.add_any_connection(url), 5)
    t = time.monotonic()
    system = await sdk.first_autopilot(20.0)
    if system is None:
        raise Fail("connect: no autopilot heartbeat on %s in 20 s" % url)
    sysid = await system.get_system_id()
    autopilot = await system.autopilot_type()
    vehicle = await system.vehicle_type()
    say(
        "connect: system %d, autopilot %s, vehicle %s, after %s (MAVSDK %s, %s)"
        % (sysid, autopilot.name, vehicle.name, since(t), await sdk.version(), url)
    )
    if sysid != 1:
        raise Fail("connect: system id %d, not 1" % sysid)

    info = InfoAsync(system)
    telemetry = TelemetryAsync(system)
    param = ParamAsync(system)
    action = ActionAsync(system)

    # get_version waits 0.5 s for AUTOPILOT_VERSION, which MAVSDK requests at connect
    # and every 2 s until it has one (REQUEST_MESSAGE 148, else
    # REQUEST_AUTOPILOT_CAPABILITIES).
    t = time.monotonic()
    version, err = None, None
    while version is None and time.monotonic() - t < 10:
        try:
            version = await asyncio.wait_for(info.get_version(), 5)
        except (mavsdk.MavsdkError, asyncio.TimeoutError) as e:
            err = e
            await asyncio.sleep(0.5)
    if version is None:
        raise Fail("version: no AUTOPILOT_VERSION in 10 s: %s" % err)
    say(
        "version: flight software %d.%d.%d (%s), git %s, os %d.%d.%d"
        % (
            version.flight_sw_major,
            version.flight_sw_minor,
            version.flight_sw_patch,
            version.flight_sw_version_type.name,
            version.flight_sw_git_hash,
            version.os_sw_major,
            version.os_sw_minor,
            version.os_sw_patch,
        )
    )

    att = await first("attitude", telemetry.subscribe_attitude_euler(), 5)
    say(
        "attitude: roll %.2f deg, pitch %.2f deg, yaw %.2f deg"
        % (att.roll_deg, att.pitch_deg, att.yaw_deg)
    )
    bat = await first(
        "battery with a voltage",
        telemetry.subscribe_battery(),
        10,
        lambda b: math.isfinite(b.voltage_v) and b.voltage_v > 0,
    )
    # BATTERY_STATUS battery_remaining -1 (unknown) reaches MAVSDK's value as it is.
    left = bat.remaining_percent
    left = "%.0f %%" % left if math.isfinite(left) and left >= 0 else "unknown"
    say("battery: %.2f V, remaining %s" % (bat.voltage_v, left))

    old = await get_param(param, "param", 15)
    say("param: %s = %.4f" % (PARAM, old))
    new = round(old + PARAM_STEP, 3)
    await set_param(param, new, "param")
    back = await get_param(param, "param read back", 10)
    if abs(back - new) > 1e-3:
        raise Fail("param: %s set to %.3f, reads back %.4f" % (PARAM, new, back))
    await set_param(param, old, "param restore")
    restored = await get_param(param, "param restore", 10)
    if abs(restored - old) > 1e-3:
        raise Fail("param: %s restored to %.4f, reads %.4f" % (PARAM, old, restored))
    say("param: %s set to %.3f, read back %.4f, restored %.4f" % (PARAM, new, back, restored))

    # COMPONENT_ARM_DISARM param1 1; the vehicle disarms by itself 10 s after arming
    # without a take-off, so take off at once.
    await step("arm", action.arm(), 10)
    say("arm: accepted")
    t = time.monotonic()
    await until("armed", telemetry.armed, lambda v: v, 5)
    say("armed: True after %s" % since(t))

    # NAV_TAKEOFF, param7 the take-off altitude (MAVSDK's local 2 m), no mode change.
    alt = await step("takeoff altitude", action.get_takeoff_altitude(), 5)
    t = time.monotonic()
    await step("takeoff", action.takeoff(), 10)
    say("takeoff: accepted (MAVSDK altitude %.1f m)" % alt)
    await until("in_air", telemetry.in_air, lambda v: v, 10)
    say("in_air: True after %s" % since(t))
    await until(
        "landed_state IN_AIR",
        telemetry.landed_state,
        lambda v: v == LandedState.IN_AIR,
        15,
    )
    say("landed_state: IN_AIR after %s" % since(t))
    # Fly a while, as a script would before landing: the vehicle climbs to its 1 m.
    await asyncio.sleep(HOVER_S)
    say("hovered %.0f s" % HOVER_S)

    t = time.monotonic()
    await step("land", action.land(), 10)
    say("land: accepted")
    await until(
        "landed_state ON_GROUND",
        telemetry.landed_state,
        lambda v: v == LandedState.ON_GROUND,
        30,
    )
    await until("in_air False", telemetry.in_air, lambda v: not v, 5)
    say("landed_state: ON_GROUND, in_air False, after %s" % since(t))
    await until("armed False (disarm on touchdown)", telemetry.armed, lambda v: not v, 10)
    say("armed: False after %s" % since(t))

    say(
        "ok: MAVSDK %s: version %d.%d.%d, %s %.3f set and restored, armed, took off, "
        "in air, landed, disarmed, in %s"
        % (
            mavsdk.__version__,
            version.flight_sw_major,
            version.flight_sw_minor,
            version.flight_sw_patch,
            PARAM,
            new,
            since(T0),
        )
    )
    # Destroyed here, not at exit: the library's threads reach into it.
    done = threading.Thread(target=sdk.destroy, daemon=True)
    done.start()
    done.join(3)


async def main(port):
    try:
        await asyncio.wait_for(fly(port), OVERALL_S)
    except asyncio.TimeoutError:
        raise Fail("the whole flight took more than %.0f s" % OVERALL_S)


def run():
    if len(sys.argv) != 2 or not sys.argv[1].isdigit():
        say("FAIL: usage: python3 mavsdk_flight.py PORT")
        hard_exit(1)
    port = int(sys.argv[1])
    # Past asyncio: a call blocked in the library cannot keep the process alive.
    watchdog = threading.Timer(
        OVERALL_S + 15,
        lambda: (say("FAIL: stuck past %.0f s" % (OVERALL_S + 15)), hard_exit(1)),
    )
    watchdog.daemon = True
    watchdog.start()
    code = 0
    try:
        asyncio.run(main(port))
    except Fail as e:
        say("FAIL: %s" % e)
        code = 1
    except Exception as e:  # noqa: BLE001 - any surprise is a failure with its name
        say("FAIL: %s: %s" % (type(e).__name__, e))
        code = 1
    hard_exit(code)


if __name__ == "__main__":
    run()
