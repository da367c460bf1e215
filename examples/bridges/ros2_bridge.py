#!/usr/bin/env python3
"""gnm process-driver bridge for a ROS 2 robot (rclpy).

gnm sends `cmd <v> <vy> <w>` / `stop` / `quit` on stdin; this node publishes them as
geometry_msgs/Twist on --cmd-vel, and answers with `odom` lines from nav_msgs/Odometry on --odom
and `frame` lines from sensor_msgs/Image on --image (rgb8, bgr8 or mono8, written as PPM/PGM
files; or give the driver a `camera:` and leave --image empty).

    driver:
      type: process
      command: python3
      args: [bridges/ros2_bridge.py, --cmd-vel, /cmd_vel, --odom, /odom, --image, /camera/image_raw]

Needs a sourced ROS 2 install (rclpy, geometry_msgs, nav_msgs, sensor_msgs). Not exercised by
gnm's tests: Debian 12 packages no ROS 2 (its ROS 1 is what the `ros` driver uses).
"""
import argparse
import math
import os
import sys
import threading

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image

p = argparse.ArgumentParser()
p.add_argument("--cmd-vel", default="/cmd_vel")
p.add_argument("--odom", default="/odom")
p.add_argument("--image", default="", help="sensor_msgs/Image topic; empty: no frames")
p.add_argument("--frames", default="/tmp/gnm_ros2_frames", help="folder for frame files")
args = p.parse_args()

out_lock = threading.Lock()


def say(line):
    with out_lock:
        sys.stdout.write(line + "\n")
        sys.stdout.flush()


rclpy.init()
node = rclpy.create_node("gnm_bridge")
cmd_pub = node.create_publisher(Twist, args.cmd_vel, 1)


def on_odom(m):
    q = m.pose.pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    say("odom %.3f %.4f %.4f %.4f" % (t, m.pose.pose.position.x, m.pose.pose.position.y, yaw))


frame_count = [0]


def on_image(m):
    channels = {"rgb8": 3, "bgr8": 3, "mono8": 1}.get(m.encoding)
    if channels is None:
        say("log image encoding %s not handled here: give the driver a camera instead" % m.encoding)
        return
    rows = [bytes(m.data[r * m.step : r * m.step + m.width * channels]) for r in range(m.height)]
    if m.encoding == "bgr8":  # PPM is RGB
        rows = [bytes(b for i in range(0, len(r), 3) for b in (r[i + 2], r[i + 1], r[i])) for r in rows]
    path = os.path.join(args.frames, "frame%d.%s" % (frame_count[0] % 3, "pgm" if channels == 1 else "ppm"))
    with open(path + ".tmp", "wb") as f:
        f.write(b"P%d %d %d 255\n" % (5 if channels == 1 else 6, m.width, m.height))
        f.write(b"".join(rows))
    os.replace(path + ".tmp", path)  # gnm never reads a half-written frame
    frame_count[0] += 1
    say("frame " + path)


node.create_subscription(Odometry, args.odom, on_odom, 1)
if args.image:
    os.makedirs(args.frames, exist_ok=True)
    node.create_subscription(Image, args.image, on_image, 1)
threading.Thread(target=rclpy.spin, args=(node,), daemon=True).start()
say("health ok")


def publish(v, vy, w):
    t = Twist()
    t.linear.x, t.linear.y, t.angular.z = v, vy, w
    cmd_pub.publish(t)


for line in sys.stdin:
    parts = line.split()
    if parts and parts[0] == "cmd":
        publish(*(float(x) for x in parts[1:4]))
    elif parts and parts[0] == "stop":
        publish(0.0, 0.0, 0.0)
    elif parts and parts[0] == "quit":
        break
publish(0.0, 0.0, 0.0)  # stdin closed or quit: the base stops whatever happened
node.destroy_node()
rclpy.shutdown()
