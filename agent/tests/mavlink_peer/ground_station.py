"""A pymavlink ground station that flies `aerie sitl`: arm, take off, offboard setpoints, land.

It prints one line per stage and exits 0 when the vehicle has flown to the setpoint and landed
disarmed, 1 (with the reason) otherwise. Every wait is bounded.

    python ground_station.py --connect udpout:127.0.0.1:14540 [--east 0.5 --north 0.5 --up 1.0]
"""

import argparse
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mav  # noqa: E402

OFFBOARD = 6 << 16
POSITION_ONLY = 0b110111111000


def fail(why):
    print("FAIL", why, flush=True)
    sys.exit(1)


class Station:
    def __init__(self, address):
        self.conn = mavutil.mavlink_connection(address, source_system=255, source_component=190)
        self.position = None  # NED
        self.mode = None
        self.armed = False
        self.landed = None
        self.acks = []
        self.last_beat = 0.0
        self.target = None  # NED setpoint streamed while set
        self.last_setpoint = 0.0
        self.positions_seen = 0

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while True:
            now = time.monotonic()
            if now - self.last_beat > 1.0:
                self.conn.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE)
                self.last_beat = now
            if self.target is not None and now - self.last_setpoint > 0.05:  # 20 Hz
                x, y, z = self.target
                self.conn.mav.set_position_target_local_ned_send(
                    0, 1, 1, mav.MAV_FRAME_LOCAL_NED, POSITION_ONLY, x, y, z, 0, 0, 0, 0, 0, 0, 0, 0)
                self.last_setpoint = now
            msg = self.conn.recv_match(blocking=True, timeout=0.01)
            if msg is not None and msg.get_srcSystem() == 1:
                kind = msg.get_type()
                if kind == "HEARTBEAT":
                    self.mode = msg.custom_mode
                    self.armed = bool(msg.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
                elif kind == "LOCAL_POSITION_NED":
                    self.position = (msg.x, msg.y, msg.z)
                    self.positions_seen += 1
                elif kind == "EXTENDED_SYS_STATE":
                    self.landed = msg.landed_state
                elif kind == "COMMAND_ACK":
                    self.acks.append((msg.command, msg.result))
            if now >= end:
                return

    def command(self, cmd, *params):
        params = list(params) + [0.0] * (7 - len(params))
        for _ in range(3):
            self.acks.clear()
            self.conn.mav.command_long_send(1, 1, cmd, 0, *params)
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                self.pump(0.02)
                for c, result in self.acks:
                    if c == cmd:
                        return result
        fail(f"no COMMAND_ACK for command {cmd}")

    def wait_for(self, what, limit_s, done):
        end = time.monotonic() + limit_s
        while time.monotonic() < end:
            self.pump(0.05)
            if done():
                print("OK", what, flush=True)
                return
        fail(f"{what}: not within {limit_s} s (position {self.position}, mode {self.mode}, armed {self.armed})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--connect", required=True)
    ap.add_argument("--north", type=float, default=0.5)
    ap.add_argument("--east", type=float, default=0.5)
    ap.add_argument("--up", type=float, default=0.8)
    a = ap.parse_args()
    gs = Station(a.connect)
    gs.wait_for("heartbeat and position", 10, lambda: gs.mode is not None and gs.position is not None)
    seen, start = gs.positions_seen, time.monotonic()
    gs.pump(1.0)
    print("TELEMETRY_HZ %.1f" % ((gs.positions_seen - seen) / (time.monotonic() - start)), flush=True)

    # Offboard before any setpoint must be refused: PX4 wants > 1 s of them first.
    if gs.command(mav.MAV_CMD_DO_SET_MODE, 1, 6) == mav.MAV_RESULT_ACCEPTED:
        fail("offboard engaged without a setpoint stream")
    print("OK offboard refused without setpoints", flush=True)

    if gs.command(mav.MAV_CMD_COMPONENT_ARM_DISARM, 1) != mav.MAV_RESULT_ACCEPTED:
        fail("arming refused")
    gs.wait_for("armed", 5, lambda: gs.armed)
    amsl = 488.0 + a.up
    if gs.command(mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, float("nan"), float("nan"), float("nan"), amsl) != mav.MAV_RESULT_ACCEPTED:
        fail("take-off refused")
    gs.wait_for("climbed", 15, lambda: abs(-gs.position[2] - a.up) < 0.1)

    gs.target = (a.north, a.east, -a.up)
    gs.pump(1.5)  # stream > 1 s first
    if gs.command(mav.MAV_CMD_DO_SET_MODE, 1, 6) != mav.MAV_RESULT_ACCEPTED:
        fail("offboard refused after 1.5 s of setpoints")
    gs.wait_for("in offboard", 3, lambda: gs.mode == OFFBOARD)
    gs.wait_for("at the setpoint", 15, lambda: sum((p - t) ** 2 for p, t in zip(gs.position, gs.target)) < 0.1 ** 2)

    gs.target = None
    if gs.command(mav.MAV_CMD_NAV_LAND) != mav.MAV_RESULT_ACCEPTED:
        fail("landing refused")
    gs.wait_for("landed and disarmed", 20,
                lambda: gs.landed == mav.MAV_LANDED_STATE_ON_GROUND and not gs.armed)
    print("PASS", flush=True)


if __name__ == "__main__":
    main()
