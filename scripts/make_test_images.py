#!/usr/bin/python3
"""Write deterministic test pictures for preprocessing and parity tests.

    make_test_images.py DIR [--size 160x120] [--frames 8]

DIR/frame_00.png ... frame_NN.png   --frames pictures at --size (default 160x120, the LoCoBot
                                    camera): gradients, a checkerboard, a disc, pixel noise;
                                    each a different seed
DIR/wide_1280x720.jpg               16:9 JPEG: the 4:3 crop removes 160 columns each side
DIR/narrow_100x90.png               wider than tall but narrower than 4:3: the crop box
                                    (120 x 90) is wider than the image, so it zero-pads
DIR/square_100x100.png              not wider than tall: crop to 100 x 75, top offset
                                    round(12.5) = 12 (round half to even)
DIR/portrait_90x120.png             crop height int(90 / (4/3)) = 67 (truncated)
DIR/odd_171x128.png                 crop 170 wide, left offset round(0.5) = 0 (half to even)
The pictures depend only on NumPy's default_rng(seed) streams and OpenCV's encoders.
"""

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


if __name__ == "__main__":
    sys.exit(main())
