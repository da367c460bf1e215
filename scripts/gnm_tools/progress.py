"""A progress bar with samples/s and ETA (python3-tqdm) on rank 0, or nothing."""

import sys
from typing import Optional


class Progress:
    """tqdm bar counting samples; ``print`` writes above the bar (or plainly without one)."""

    def __init__(self, mode: str, total_samples: Optional[int], done_samples: int,
                 enabled: bool = True) -> None:
        self.bar = None
        want = enabled and (mode == "bar" or (mode == "auto" and sys.stderr.isatty()))
        if want:
            try:
                from tqdm import tqdm
            except ImportError:
                print("warning: python3-tqdm is not installed: no progress bar",
                      file=sys.stderr)
                return
            self.bar = tqdm(total=total_samples, initial=done_samples, unit="sample",
                            unit_scale=True, dynamic_ncols=True, smoothing=0.1,
                            file=sys.stderr, mininterval=0.5)

    def update(self, samples: int, **postfix) -> None:
        if self.bar is not None:
            self.bar.update(samples)
            if postfix:
                self.bar.set_postfix(postfix, refresh=False)

    def print(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=sys.stdout)
            sys.stdout.flush()
        else:
            print(text, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
