#!/usr/bin/python3
"""PyTorch reference answers for a bundle, for the C++ runtime's parity tests.

    reference_outputs.py BUNDLE.yaml --checkpoint F.pth --context IMG... --goal IMG...
                         --out ref.yaml [--threads 2]

--context takes context_size + 1 images, oldest first, current frame last; --goal one or more
goal images (each is scored against the same observation, as a localisation query does).
Every image is read with OpenCV (cv2.imread, BGR -> RGB: the decoder the C++ side uses) and
preprocessed with the authors' own libraries exactly as the bundle's ``preprocess`` says
(gnm_tools.preprocess.preprocess_frame: Pillow bicubic after the 4:3 crop, or torch bilinear);
the NumPy re-implementation of the same algorithm (preprocess_frame_spec, what C++ ports) is
checked against it. The PyTorch model from the checkpoint then gives, per goal, the
distance and the waypoints after cumsum + angle normalisation (the authors' forward), plus the
raw head and the observation embedding. The bundle's ONNX graphs are run through OpenCV as well
and their max abs difference from PyTorch is recorded.

Written next to ref.yaml (stem = ref): raw little-endian arrays in C order, each listed in
ref.yaml under ``tensors`` with its dtype and shape:
    ref.context<i>.f32, ref.goal<j>.f32   each preprocessed frame, [3, H, W]
    ref.context<i>.resized.u8, ...        crop_4_3_bicubic only: the uint8 RGB [H, W, 3] image
                                          right after Pillow's resize (the bicubic port's
                                          bit-exact target, before / 255 and normalisation)
    ref.obs_img.f32                       [1, 3(k+1), H, W] network input
    ref.goal_img.f32                      [N, 3(k+2), H, W] (observation channels + goal j)
    ref.obs_encoding.f32                  [1, E]
    ref.dist.f32 [N, 1], ref.action_raw.f32 [N, L*4], ref.waypoints.f32 [N, L, 4]
ref.yaml also lists, per image, its decoded size and crop box, and per goal the distance and
waypoints as numbers (shortest repr of each float32, so they parse back exactly).
Exit 2 on bad input (missing or unreadable files, wrong image count, bundle/checkpoint mismatch).
"""

import sys

from gnm_tools.reference_outputs import main

if __name__ == "__main__":
    sys.exit(main())
