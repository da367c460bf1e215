#!/usr/bin/env python3
"""A ROS 1 robot for the ros driver's tests: publishes camera images (in the encoding asked for)
and odometry, and logs every geometry_msgs/Twist it receives on /cmd_vel to --log."""
import argparse
import math
import struct

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image

p = argparse.ArgumentParser()
p.add_argument("--log", required=True)
p.add_argument("--encoding", default="rgb8", choices=["rgb8", "bgr8", "mono16", "bgra8"])
args, _ = p.parse_known_args()

log = open(args.log, "a", buffering=1)
W, H = 40, 30


def image():
    """Left half red, right half blue (for mono16: left dark, right bright)."""
    m = Image(height=H, width=W, encoding=args.encoding, is_bigendian=0)
    if args.encoding == "mono16":
        row = struct.pack("<%dH" % W, *([1000] * (W // 2) + [60000] * (W // 2)))
    else:
        red, blue = {"rgb8": ((255, 0, 0), (0, 0, 255)), "bgr8": ((0, 0, 255), (255, 0, 0)),
                     "bgra8": ((0, 0, 255, 255), (255, 0, 0, 255))}[args.encoding]
        row = bytes(red) * (W // 2) + bytes(blue) * (W // 2)
    m.step = len(row)
    m.data = row * H
    return m


def on_twist(t):
    log.write("twist %.4f %.4f %.4f\n" % (t.linear.x, t.linear.y, t.angular.z))


rospy.init_node("ros_test_robot", disable_signals=True)
images = rospy.Publisher("/camera/image_raw", Image, queue_size=1)
odom = rospy.Publisher("/odom", Odometry, queue_size=1)
rospy.Subscriber("/cmd_vel", Twist, on_twist)
yaw = 0.3
rate = rospy.Rate(20)
while not rospy.is_shutdown():
    images.publish(image())
    o = Odometry()
    o.pose.pose.position.x, o.pose.pose.position.y = 1.5, -0.5
    o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    odom.publish(o)
    try:
        rate.sleep()
    except rospy.ROSInterruptException:
        break
