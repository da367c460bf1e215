"""Batches indexed by step, made in the main process or in DataLoader worker processes.

Every batch is a pure function of (seed, step) (train.py's make_step), so worker processes
(--workers N) give exactly the batches the main process would, in the same order: worker w
makes steps start + w, start + w + N, ... and torch's DataLoader hands them out round-robin.
A resumed run starts the stream at its checkpoint's step.
"""

from typing import Callable, Iterator, Optional


def step_batches(make_step: Callable[[int], tuple], start: int, stop: Optional[int],
                 workers: int, pin_memory: bool = False, prefetch: int = 2) -> Iterator[tuple]:
    """Iterator over make_step(start), make_step(start + 1), ... (up to ``stop`` exclusive)."""
    end = stop if stop is not None else start + 10 ** 12
    if workers <= 0:
        return (make_step(s) for s in range(start, end))
    import torch
    from torch.utils.data import DataLoader, IterableDataset, get_worker_info

    class _Steps(IterableDataset):
        def __iter__(self):
            info = get_worker_info()
            wid, n = (info.id, info.num_workers) if info is not None else (0, 1)
            for s in range(start + wid, end, n):
                yield make_step(s)

    # batch_size=None: each item is already a batch; workers are forked, so the frame array
    # is shared copy-on-write, not pickled; DataLoader sets one torch thread per worker
    loader = DataLoader(_Steps(), batch_size=None, num_workers=workers,
                        prefetch_factor=prefetch, pin_memory=pin_memory,
                        persistent_workers=False)
    del torch
    return iter(loader)
