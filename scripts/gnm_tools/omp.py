"""OMP_WAIT_POLICY for torch's OpenMP threads (train.py, eval_offline.py, bench scripts)."""

import os
import sys


def set_omp_wait_policy(policy: str) -> None:
    """OMP_WAIT_POLICY for torch's OpenMP threads; must run before torch is imported.

    "passive" (the default) makes idle threads sleep instead of spinning. On 2 cores shared with
    compilers, spinning threads steal the CPU the working thread needs: measured here, a
    width-0.5 step took 1.5 s passive vs 4.0 s with the default policy (load ~6), and 1.9 s vs
    31 s with ACTIVE (load ~10). An OMP_WAIT_POLICY already in the environment wins.
    """
    if policy != "default" and "OMP_WAIT_POLICY" not in os.environ:
        if "torch" in sys.modules:
            print("warning: torch already imported; --omp-wait has no effect", file=sys.stderr)
        os.environ["OMP_WAIT_POLICY"] = policy.upper()
