"""A minimal PX4-like multicopter autopilot on pymavlink, for aerie's MavlinkVehicle tests
(with --ardupilot, ArduPilot Copter's modes and guided rules instead).

It is deliberately written against pymavlink alone (not aerie's Rust MAVLink code), so the
adapter is checked against an independent implementation of the protocol:

- heartbeats at 1 Hz with PX4's custom modes (main << 16 | sub << 24);
- COMMAND_ACK for ARM_DISARM (400), NAV_TAKEOFF (22), NAV_LAND (21), DO_SET_MODE (176),
  IMAGE_START_CAPTURE (2000);
- OFFBOARD engages only after more than 1 s of SET_POSITION_TARGET_LOCAL_NED at more than
  2 Hz; without setpoints for COM_OF_LOSS_T (1 s) it falls back to Hold (AUTO.LOITER), and
  lands after --land-after-hold-s more;
- a point-mass that flies toward its setpoint at up to 2 m/s;
- LOCAL_POSITION_NED, ATTITUDE, GLOBAL_POSITION_INT at 50 Hz, SYS_STATUS (a draining
  battery) and EXTENDED_SYS_STATE (landed state) at 5 Hz.

Faults for the tests: --deny CMD, --no-ack CMD, --garbage, --second-system, --pilot-after-s,
--silent-after-s (the link goes dead one way: it hears everything and sends nothing).
A change of mode is announced by a heartbeat at once, as PX4 does, so a takeover is seen
within a frame. It prints "PORT <n>" once it listens, and exits when its stdin closes or after
--max-s, printing what it received and, after the first fault (a denial, the pilot's switch,
the silence), how much more: "AFTER_FAULT <fault> SETPOINTS <n> LAST_S <s> COMMANDS <names>".
"""

import argparse
import math
import os
import random
import sys
import threading
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

MAIN_POSCTL, MAIN_AUTO, MAIN_OFFBOARD = 3, 4, 6
AUTO_TAKEOFF, AUTO_LOITER, AUTO_LAND = 2, 3, 6
COM_OF_LOSS_T = 1.0
OFFBOARD_STREAM_S = 1.0
HOME = (47.397742, 8.545594, 488.0)  # lat, lon, AMSL: PX4 SITL's default home
COMMANDS = {
    "arm": mav.MAV_CMD_COMPONENT_ARM_DISARM,
    "takeoff": mav.MAV_CMD_NAV_TAKEOFF,
    "land": mav.MAV_CMD_NAV_LAND,
    "mode": mav.MAV_CMD_DO_SET_MODE,
    "capture": mav.MAV_CMD_IMAGE_START_CAPTURE,
}


def custom_mode(main, sub=0):
    return (main << 16) | (sub << 24)


class Autopilot:
    def __init__(self, args):
        self.args = args
        self.t0 = time.monotonic()
        self.mode = custom_mode(MAIN_AUTO, AUTO_LOITER)
        self.armed = False
        self.pos = [0.0, 0.0, 0.0]  # NED
        self.vel = [0.0, 0.0, 0.0]
        self.target = None  # NED position the current mode flies to
        self.yaw = 0.0
        self.battery = args.battery
        self.setpoint_times = []
        self.last_setpoint = None
        self.offboard_since = None
        self.hold_since_loss = None
        self.deny = set(COMMANDS[c] for c in args.deny)
        self.no_ack = set(COMMANDS[c] for c in args.no_ack)
        self.setpoints_received = 0
        self.captures = 0
        self.fault = None  # (name, time) of the first fault
        self.after_fault_setpoints = []  # seconds after the fault
        self.after_fault_commands = []

    def fault_at(self, name, now):
        if self.fault is None:
            self.fault = (name, now)

    def heard(self, kind, now, command=None):
        if self.fault is None:
            return
        if kind == "setpoint":
            self.after_fault_setpoints.append(now - self.fault[1])
        else:
            self.after_fault_commands.append(str(command))

    def silent(self, now):
        s = self.args.silent_after_s
        if s is None or self.offboard_since is None or now - self.offboard_since <= s:
            return False
        self.fault_at("silence", self.offboard_since + s)
        return True

    def now(self):
        return time.monotonic() - self.t0

    def in_air(self):
        return self.pos[2] < -0.05

    def main_sub(self):
        return (self.mode >> 16) & 0xFF, (self.mode >> 24) & 0xFF

    def streaming(self, now):
        """More than 1 s of setpoints, none more than 0.5 s apart (> 2 Hz), the last recent."""
        times = self.setpoint_times
        if not times or now - times[-1] > 0.5:
            return False
        start = times[-1]
        for earlier in reversed(times[:-1]):
            if start - earlier > 0.5:
                break
            start = earlier
        return times[-1] - start > OFFBOARD_STREAM_S

    def command(self, msg, now):
        cmd = msg.command
        if cmd in self.no_ack:
            return None
        if cmd in self.deny:
            self.fault_at("denial", now)
            return mav.MAV_RESULT_DENIED
        if cmd == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            if msg.param1 >= 0.5:
                self.armed = True
                return mav.MAV_RESULT_ACCEPTED
            if self.in_air() and int(msg.param2) != 21196:
                return mav.MAV_RESULT_DENIED
            self.armed = False
            self.target = None
            if self.in_air():
                self.vel = [0.0, 0.0, 2.0]  # motors stopped: it falls
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_NAV_TAKEOFF:
            if not self.armed:
                return mav.MAV_RESULT_DENIED
            climb = 2.5 if math.isnan(msg.param7) else msg.param7 - HOME[2]
            self.target = [self.pos[0], self.pos[1], -climb]
            self.mode = custom_mode(MAIN_AUTO, AUTO_TAKEOFF)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_NAV_LAND:
            self.mode = custom_mode(MAIN_AUTO, AUTO_LAND)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_DO_SET_MODE:
            main, sub = int(msg.param2), int(msg.param3)
            if main == MAIN_OFFBOARD:
                if not self.streaming(now):
                    return mav.MAV_RESULT_TEMPORARILY_REJECTED
                self.offboard_since = now
            self.mode = custom_mode(main, sub)
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_IMAGE_START_CAPTURE:
            self.captures += 1
            return mav.MAV_RESULT_ACCEPTED
        return mav.MAV_RESULT_UNSUPPORTED

    autopilot_id = mav.MAV_AUTOPILOT_PX4

    def step(self, dt, now):
        self.rules(now)
        self.fly(dt)

    def rules(self, now):
        main, sub = self.main_sub()
        if main == MAIN_OFFBOARD:
            if self.last_setpoint is None or now - self.last_setpoint[0] > COM_OF_LOSS_T:
                self.mode = custom_mode(MAIN_AUTO, AUTO_LOITER)  # COM_OBL_RC_ACT: Hold
                self.hold_since_loss = now
                self.target = list(self.pos)
            else:
                self.target = list(self.last_setpoint[1])
                if self.args.pilot_after_s is not None and now - self.offboard_since > self.args.pilot_after_s:
                    self.mode = custom_mode(MAIN_POSCTL)  # the pilot flips the switch
                    self.target = list(self.pos)
                    self.fault_at("pilot", now)
        elif main == MAIN_AUTO and sub == AUTO_LOITER and self.hold_since_loss is not None:
            if now - self.hold_since_loss > self.args.land_after_hold_s:
                self.mode = custom_mode(MAIN_AUTO, AUTO_LAND)
        main, sub = self.main_sub()
        if main == MAIN_AUTO and sub == AUTO_TAKEOFF and self.target and abs(self.pos[2] - self.target[2]) < 0.05:
            self.mode = custom_mode(MAIN_AUTO, AUTO_LOITER)
        if main == MAIN_AUTO and sub == AUTO_LAND:
            self.target = [self.pos[0], self.pos[1], 0.0]
            if not self.in_air() and self.armed:
                self.armed = False  # PX4 disarms on touchdown

    def fly(self, dt):
        if self.armed and self.target is not None:
            for i in range(3):
                err = self.target[i] - self.pos[i]
                self.vel[i] = max(-2.0, min(2.0, 2.0 * err))
        elif not self.armed and not self.in_air():
            self.vel = [0.0, 0.0, 0.0]
        for i in range(3):
            self.pos[i] += self.vel[i] * dt
        if self.pos[2] > 0.0:
            self.pos[2], self.vel[2] = 0.0, 0.0
        if self.armed:
            self.battery = max(0.0, self.battery - self.args.battery_drain * dt)


class ArduCopter(Autopilot):
    """The same point mass behind ArduPilot Copter's rules: numbered modes, GUIDED for
    setpoints (no stream needed first), take-off altitude above home, GUID_TIMEOUT."""

    GUIDED, LAND, POSHOLD = 4, 9, 16
    GUID_TIMEOUT = 3.0
    autopilot_id = mav.MAV_AUTOPILOT_ARDUPILOTMEGA

    def __init__(self, args):
        super().__init__(args)
        self.mode = 0  # STABILIZE

    def command(self, msg, now):
        cmd = msg.command
        if cmd in self.no_ack:
            return None
        if cmd in self.deny:
            return mav.MAV_RESULT_DENIED
        if cmd == mav.MAV_CMD_NAV_TAKEOFF:
            if not self.armed or self.mode != self.GUIDED:
                return mav.MAV_RESULT_DENIED
            self.target = [self.pos[0], self.pos[1], -msg.param7]
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_NAV_LAND:
            self.mode = self.LAND
            return mav.MAV_RESULT_ACCEPTED
        if cmd == mav.MAV_CMD_DO_SET_MODE:
            self.mode = int(msg.param2)
            return mav.MAV_RESULT_ACCEPTED
        return super().command(msg, now)

    def rules(self, now):
        if self.mode == self.GUIDED and self.last_setpoint is not None:
            if self.offboard_since is None:
                self.offboard_since = now  # the pilot's timer runs from the first setpoint
            if now - self.last_setpoint[0] <= self.GUID_TIMEOUT:
                self.target = list(self.last_setpoint[1])
            if self.args.pilot_after_s is not None and now - self.offboard_since > self.args.pilot_after_s:
                self.mode = self.POSHOLD
                self.target = list(self.pos)
        if self.mode == self.LAND:
            self.target = [self.pos[0], self.pos[1], 0.0]
            if not self.in_air() and self.armed:
                self.armed = False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--listen", default="127.0.0.1:0")
    ap.add_argument("--max-s", type=float, default=60.0)
    ap.add_argument("--battery", type=float, default=0.9)
    ap.add_argument("--battery-drain", type=float, default=0.0, help="charge lost per armed second")
    ap.add_argument("--land-after-hold-s", type=float, default=2.0)
    ap.add_argument("--deny", action="append", default=[], choices=sorted(COMMANDS))
    ap.add_argument("--no-ack", action="append", default=[], choices=sorted(COMMANDS))
    ap.add_argument("--garbage", action="store_true", help="noise and truncated frames at 10 Hz")
    ap.add_argument("--second-system", action="store_true", help="another autopilot and a GCS beat too")
    ap.add_argument("--pilot-after-s", type=float, default=None, help="pilot takes over after S s of offboard")
    ap.add_argument("--silent-after-s", type=float, default=None, help="sends nothing more after S s of offboard")
    ap.add_argument("--ardupilot", action="store_true", help="ArduPilot Copter's modes instead of PX4's")
    ap.add_argument("--mav-type", type=int, default=mav.MAV_TYPE_QUADROTOR, help="MAV_TYPE in the heartbeat")
    ap.add_argument("--photo-url", default="", help="CAMERA_IMAGE_CAPTURED's file_url")
    ap.add_argument("--telemetry-hz", type=float, default=50.0)
    args = ap.parse_args()

    conn = mavutil.mavlink_connection("udpin:" + args.listen, source_system=1, source_component=1)
    print("PORT", conn.port.getsockname()[1], flush=True)
    conn.port.setblocking(False)
    other = mav.MAVLink(None, srcSystem=2, srcComponent=1)
    gcs = mav.MAVLink(None, srcSystem=255, srcComponent=190)

    closed = threading.Event()

    def watch_stdin():
        sys.stdin.read()
        closed.set()

    threading.Thread(target=watch_stdin, daemon=True).start()

    apl = ArduCopter(args) if args.ardupilot else Autopilot(args)
    rng = random.Random(7)
    period = 0.005
    next_tel = next_hb = next_slow = next_fault = 0.0
    last_mode_sent = None
    last = apl.now()
    while not closed.is_set() and apl.now() < args.max_s:
        now = apl.now()
        while True:
            try:
                msg = conn.recv_msg()
            except (ConnectionRefusedError, OSError):
                msg = None
            if msg is None:
                break
            kind = msg.get_type()
            if kind == "SET_POSITION_TARGET_LOCAL_NED":
                apl.heard("setpoint", now)
                apl.setpoints_received += 1
                apl.setpoint_times.append(now)
                del apl.setpoint_times[:-200]
                apl.last_setpoint = (now, (msg.x, msg.y, msg.z))
            elif kind == "COMMAND_LONG" and msg.target_system in (0, 1):
                apl.heard("command", now, msg.command)
                result = apl.command(msg, now)
                if result is not None and not apl.silent(now):
                    conn.mav.command_ack_send(msg.command, result)
                    if msg.command == mav.MAV_CMD_IMAGE_START_CAPTURE and result == mav.MAV_RESULT_ACCEPTED:
                        conn.mav.camera_image_captured_send(
                            int(now * 1000), int(time.time() * 1e6), 0, 0, 0, 0, 0, [1, 0, 0, 0],
                            int(msg.param4), 1, args.photo_url.encode())
        apl.step(now - last, now)
        last = now
        if not conn.clients or apl.silent(now):
            time.sleep(period)
            continue
        if now >= next_hb or apl.mode != last_mode_sent:
            next_hb = now + 1.0
            last_mode_sent = apl.mode
            base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mav.MAV_MODE_FLAG_SAFETY_ARMED if apl.armed else 0)
            conn.mav.heartbeat_send(args.mav_type, apl.autopilot_id, base, apl.mode,
                                    mav.MAV_STATE_ACTIVE if apl.armed else mav.MAV_STATE_STANDBY)
            if args.second_system:
                conn.write(other.heartbeat_encode(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4,
                                                  mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                                  custom_mode(MAIN_POSCTL), mav.MAV_STATE_STANDBY).pack(other))
                conn.write(gcs.heartbeat_encode(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0,
                                                mav.MAV_STATE_ACTIVE).pack(gcs))
        if now >= next_tel:
            next_tel = now + 1.0 / args.telemetry_hz
            ms = int(now * 1000) & 0xFFFFFFFF
            p, v = apl.pos, apl.vel
            conn.mav.local_position_ned_send(ms, p[0], p[1], p[2], v[0], v[1], v[2])
            conn.mav.attitude_send(ms, 0.0, 0.0, apl.yaw, 0.0, 0.0, 0.0)
            lat = HOME[0] + p[0] / 111_111.0
            lon = HOME[1] + p[1] / (111_111.0 * math.cos(math.radians(HOME[0])))
            conn.mav.global_position_int_send(ms, int(lat * 1e7), int(lon * 1e7), int((HOME[2] - p[2]) * 1000),
                                              int(-p[2] * 1000), int(v[0] * 100), int(v[1] * 100), int(v[2] * 100),
                                              0)
            if args.second_system:
                # The other autopilot claims to be somewhere else entirely.
                conn.write(other.local_position_ned_encode(ms, 50.0, 50.0, -10.0, 0, 0, 0).pack(other))
        if now >= next_slow:
            next_slow = now + 0.2
            conn.mav.sys_status_send(0, 0, 0, 500, 15800, 1000, int(apl.battery * 100), 0, 0, 0, 0, 0, 0)
            landed = mav.MAV_LANDED_STATE_IN_AIR if apl.in_air() else mav.MAV_LANDED_STATE_ON_GROUND
            conn.mav.extended_sys_state_send(mav.MAV_VTOL_STATE_MC, landed)
            if args.second_system:
                conn.write(other.command_ack_encode(mav.MAV_CMD_COMPONENT_ARM_DISARM, mav.MAV_RESULT_DENIED).pack(other))
        if args.garbage and now >= next_fault:
            next_fault = now + 0.1
            conn.write(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 60))))
            frame = conn.mav.heartbeat_encode(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, 0, 0, 0).pack(conn.mav)
            conn.write(frame[: len(frame) // 2])  # truncated
            corrupt = bytearray(frame)
            corrupt[-1] ^= 0xFF
            conn.write(bytes(corrupt))  # bad checksum
        time.sleep(period)
    print("SETPOINTS", apl.setpoints_received, "CAPTURES", apl.captures, flush=True)
    if apl.fault is not None:
        last = max(apl.after_fault_setpoints, default=-1.0)
        print("AFTER_FAULT", apl.fault[0], "SETPOINTS", len(apl.after_fault_setpoints),
              "LAST_S", "%.3f" % last, "COMMANDS", ",".join(apl.after_fault_commands) or "none", flush=True)


if __name__ == "__main__":
    main()
