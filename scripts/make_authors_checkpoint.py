#!/usr/bin/python3
"""Write a random GNM checkpoint exactly the way the authors' training code saves one.

    make_authors_checkpoint.py --out F.pth [--width 0.25] [--seed 0]
        [--style drive-any-robot|visualnav-transformer] [--data-parallel] [--cpu-tags]
        [--legacy-format] [--probe-out P.npz]

The file is what test code cannot download: torch.save of
  drive-any-robot:        {"epoch", "model", "optimizer", "avg_eval_loss"}
  visualnav-transformer:  {"epoch", "model", "optimizer", "avg_total_test_loss", "scheduler"}
where "model" is the whole pickled nn.Module of class gnm_train.models.gnm.GNM (or
vint_train.models.gnm.gnm.GNM), subclass of ...models.base_model.BaseModel, optionally inside
nn.DataParallel (with the GPU attributes a multi-GPU run leaves); its encoders are the
``features`` Sequential of the authors' MobileNetEncoder, made of torchvision's real blocks
(first and last layer torchvision.ops.misc.ConvNormActivation, torchvision.models.mobilenetv2.
InvertedResidual in between, whose inner layers are Conv2dNormActivation in torchvision 0.13+);
"optimizer" is a real pickled torch.optim.Adam after one step; the loss is a numpy float64;
storages are tagged "cuda:0" as a GPU run leaves them (--cpu-tags: leave them "cpu").

The authors' package is not installed: this script creates stand-in modules of those names in
sys.modules only while it builds and saves, so a reader in a fresh process meets the same
ModuleNotFoundError users meet. Weights are random; BatchNorm statistics are calibrated on
image-like inputs so outputs depend on the input and a converter's BN folding is exercised.
Width 1.0 gives the official sizes (last conv 1280, encodings 1024: 8,663,797 parameters);
below 1.0 the head shrinks too (last conv 256, encodings 128) unless --last-channel /
--encoding-size say otherwise, so the default (width 0.25) is small and fast for tests.
"""

import sys

from gnm_tools.authors_checkpoint import main

if __name__ == "__main__":
    sys.exit(main())
