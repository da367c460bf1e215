"""Deterministic test pictures for the preprocessing and parity tests (make_test_images.py;
the files it writes: its docstring)."""

import argparse
import os
import sys

import cv2

from gnm_tools import preprocess as gnm_preprocess

EXTRA = (("wide_1280x720.jpg", 1280, 720), ("narrow_100x90.png", 100, 90),
         ("square_100x100.png", 100, 100), ("portrait_90x120.png", 90, 120),
         ("odd_171x128.png", 171, 128))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Write deterministic GNM test pictures.")
    p.add_argument("dir")
    p.add_argument("--size", default="160x120", help="WIDTHxHEIGHT of the frames")
    p.add_argument("--frames", type=int, default=8)
    args = p.parse_args(argv)
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        print(f"make_test_images: error: --size '{args.size}': expected WIDTHxHEIGHT",
              file=sys.stderr)
        return 2
    os.makedirs(args.dir, exist_ok=True)
    written = []
    for i in range(args.frames):
        written.append((f"frame_{i:02d}.png", w, h, 100 + i))
    for j, (name, ew, eh) in enumerate(EXTRA):
        written.append((name, ew, eh, 200 + j))
    for name, ew, eh, seed in written:
        rgb = gnm_preprocess.test_image(ew, eh, seed)
        path = os.path.join(args.dir, name)
        params = [cv2.IMWRITE_JPEG_QUALITY, 90] if name.endswith(".jpg") else []
        if not cv2.imwrite(path, rgb[:, :, ::-1], params):
            print(f"make_test_images: error: cannot write {path}", file=sys.stderr)
            return 2
    print(f"wrote {len(written)} images to {args.dir}")
    return 0
