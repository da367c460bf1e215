#!/bin/sh
# Self-test of the Python model tools (checkpoint conversion, ONNX export, OpenCV parity,
# preprocessing spec). Needs Debian's python3 with torch, torchvision, onnx, cv2, PIL, yaml.
set -e
cd "$(dirname "$0")"
exec /usr/bin/python3 tests/test_export.py "$@"
