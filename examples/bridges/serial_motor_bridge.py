#!/usr/bin/env python3
"""gnm process-driver bridge for a differential base on a serial motor controller.

It speaks a simple line protocol to the controller (adapt `send_wheels` and `on_controller_line`
to yours): out `M <left_mm_s> <right_mm_s>`, in `E <left_ticks> <right_ticks>` encoder counts
(any other line from the controller is logged). Wheel odometry from the encoders goes to gnm as
`odom` lines; images come from the driver's `camera:` (this bridge sends no frames).

    driver:
      type: process
      command: python3
      args: [bridges/serial_motor_bridge.py, --port, /dev/ttyUSB0, --baud, 115200,
             --track, 0.235, --ticks-per-metre, 2578]
      camera: /dev/video0

Plain Python: the tty is opened with os and termios, no pyserial.
"""
import argparse
import math
import os
import select
import sys
import termios
import time
import tty

p = argparse.ArgumentParser()
p.add_argument("--port", required=True)
p.add_argument("--baud", type=int, default=115200)
p.add_argument("--track", type=float, required=True, help="distance between the wheels (m)")
p.add_argument("--ticks-per-metre", type=float, required=True)
args = p.parse_args()


def say(line):
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


try:
    fd = os.open(args.port, os.O_RDWR | os.O_NOCTTY)
except OSError as e:
    say("health cannot open %s: %s" % (args.port, e.strerror))
    sys.exit(1)
tty.setraw(fd)
attrs = termios.tcgetattr(fd)
speed = getattr(termios, "B%d" % args.baud)
attrs[4] = attrs[5] = speed  # input and output speed
termios.tcsetattr(fd, termios.TCSANOW, attrs)


def send_wheels(v, w):
    left = v - w * args.track / 2
    right = v + w * args.track / 2
    os.write(fd, b"M %d %d\n" % (round(left * 1000), round(right * 1000)))


x = y = yaw = 0.0
last_ticks = None


def on_controller_line(line):
    global x, y, yaw, last_ticks
    parts = line.split()
    if len(parts) != 3 or parts[0] != "E":
        say("log controller: " + line)
        return
    ticks = (int(parts[1]), int(parts[2]))
    if last_ticks is not None:
        dl = (ticks[0] - last_ticks[0]) / args.ticks_per_metre
        dr = (ticks[1] - last_ticks[1]) / args.ticks_per_metre
        d, dth = (dl + dr) / 2, (dr - dl) / args.track
        x += d * math.cos(yaw + dth / 2)
        y += d * math.sin(yaw + dth / 2)
        yaw = math.atan2(math.sin(yaw + dth), math.cos(yaw + dth))
        say("odom %.3f %.4f %.4f %.4f" % (time.monotonic(), x, y, yaw))
    last_ticks = ticks


send_wheels(0, 0)
say("health ok")
from_gnm, from_controller = b"", b""
try:
    while True:
        ready, _, _ = select.select([sys.stdin.fileno(), fd], [], [])
        if fd in ready:
            from_controller += os.read(fd, 256)
            while b"\n" in from_controller:
                raw, from_controller = from_controller.split(b"\n", 1)
                on_controller_line(raw.decode(errors="replace").strip())
        if sys.stdin.fileno() in ready:
            chunk = os.read(sys.stdin.fileno(), 4096)
            if not chunk:
                break  # gnm went away: stop below
            from_gnm += chunk
            while b"\n" in from_gnm:
                raw, from_gnm = from_gnm.split(b"\n", 1)
                parts = raw.decode().split()
                if parts and parts[0] == "cmd":
                    send_wheels(float(parts[1]), float(parts[3]))
                elif parts and parts[0] == "stop":
                    send_wheels(0, 0)
                elif parts and parts[0] == "quit":
                    raise SystemExit
finally:
    send_wheels(0, 0)  # whatever happened, the wheels stop
    os.close(fd)
