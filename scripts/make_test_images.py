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

import sys

from gnm_tools.fixture_images import main

if __name__ == "__main__":
    sys.exit(main())
