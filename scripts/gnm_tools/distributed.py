"""Data-parallel training plumbing for train.py, on torch.distributed (torchrun launches it).

torchrun sets WORLD_SIZE, RANK, LOCAL_RANK, MASTER_ADDR and MASTER_PORT; a plain ``train.py``
run has none of them and is a world of one, where every helper here is a no-op. Three process
groups, created once by every rank in the same order:

- the default group, formed with the long timeout so that ranks starting seconds apart (torch
  imports on a loaded machine) still meet; used for nothing else;
- ``train`` (NCCL on CUDA, gloo on CPU), used by DistributedDataParallel for the gradients and by
  SyncBatchNorm, with the short timeout (--dist-timeout-s): a peer that dies or stops answering
  in a step ends every other rank within that time with a clear message (PeerLost), no hang;
- ``ctrl`` (gloo, short timeout): the per-step agreement on stopping / evaluating /
  checkpointing, the global action-loss weight, the logged loss means and, on CPU, the
  synchronised BatchNorm statistics;
- ``slow`` (gloo, long timeout): waits that legitimately take minutes (rank 0 decoding the frame
  cache, evaluating, writing a checkpoint) and broadcasting the resumed checkpoint.

BatchNorm: a data-parallel step must compute the same update as one process with the global
batch, so the BatchNorm statistics of a training step are taken over the global batch. On CUDA
this is torch.nn.SyncBatchNorm; PyTorch 1.13's SyncBatchNorm refuses CPU tensors, so on CPU
CpuSyncBatchNorm2d does the same with a differentiable all_reduce of the per-channel sums.
"""

import datetime
import os
import signal
import sys
from typing import Any, List, Optional, Sequence

# fragments of the messages gloo / NCCL / c10d raise when a peer is gone or silent
_COMM_MARKERS = ("gloo", "nccl", "connection", "timed out", "timeout", "peer", "socket",
                 "broken pipe", "c10d", "unbound buffer")


class PeerLost(RuntimeError):
    """A collective failed: another process of the run died or stopped answering."""


class LaunchError(ValueError):
    """torchrun's environment variables are malformed (bad input: exit 2)."""


def is_comm_error(e: BaseException) -> bool:
    text = str(e).lower()
    return any(m in text for m in _COMM_MARKERS)


def env_world() -> tuple:
    """(world_size, rank, local_rank) from torchrun's environment; (1, 0, 0) outside it."""
    try:
        world = int(os.environ.get("WORLD_SIZE", "1"))
        rank = int(os.environ.get("RANK", "0"))
        local = int(os.environ.get("LOCAL_RANK", str(rank)))
    except ValueError:
        raise LaunchError("WORLD_SIZE / RANK / LOCAL_RANK must be integers (as torchrun "
                          "sets them)") from None
    if world < 1 or not 0 <= rank < world or local < 0:
        raise LaunchError(f"bad torchrun environment: WORLD_SIZE {world}, RANK {rank}, "
                          f"LOCAL_RANK {local}")
    return world, rank, local


class Dist:
    """This process's place in the run, and the collectives train.py needs."""

    def __init__(self) -> None:
        self.world, self.rank, self.local_rank = env_world()
        self.enabled = self.world > 1
        self.main = self.rank == 0
        self.train = None
        self.ctrl = None
        self.slow = None
        self.backend = None
        self.timeout_s = None

    # -- set-up -----------------------------------------------------------------------------
    def init(self, device_type: str, timeout_s: float, slow_timeout_s: float) -> None:
        if not self.enabled:
            return
        import torch.distributed as dist
        if not dist.is_available():
            raise LaunchError("this PyTorch has no torch.distributed; run one process")
        backend = "nccl" if device_type == "cuda" else "gloo"
        if backend == "nccl" and not dist.is_nccl_available():
            backend = "gloo"      # Debian's CPU build has no NCCL; gloo also moves CUDA tensors
        short = datetime.timedelta(seconds=timeout_s)
        slow = datetime.timedelta(seconds=max(slow_timeout_s, timeout_s))
        try:
            dist.init_process_group(backend, timeout=slow)
            self.train = dist.new_group(backend=backend, timeout=short)
            self.ctrl = dist.new_group(backend="gloo", timeout=short)
            self.slow = dist.new_group(backend="gloo", timeout=slow)
        except RuntimeError as e:
            raise PeerLost(f"could not form the process group ({first_line(e)})") from None
        self.backend = backend
        self.timeout_s = timeout_s

    def close(self) -> None:
        if self.enabled:
            import torch.distributed as dist
            if dist.is_initialized():
                dist.destroy_process_group()

    # -- collectives (no-ops in a world of one) ---------------------------------------------
    def agree(self, flags: Sequence[int]) -> List[int]:
        """Element-wise max of small integer flags over all ranks (one gloo all_reduce)."""
        return self._max_flags(flags, self.ctrl)

    def agree_slow(self, flags: Sequence[int]) -> List[int]:
        """agree() on the long-timeout group (after work of one rank that may take minutes)."""
        return self._max_flags(flags, self.slow)

    def _max_flags(self, flags: Sequence[int], group) -> List[int]:
        if not self.enabled:
            return [int(f) for f in flags]
        import torch
        import torch.distributed as dist
        t = torch.tensor([int(f) for f in flags], dtype=torch.int64)
        self._call(dist.all_reduce, t, op=dist.ReduceOp.MAX, group=group)
        return [int(v) for v in t.tolist()]

    def sum_floats(self, values: Sequence[float]) -> List[float]:
        """Sum of float64 values over all ranks."""
        if not self.enabled:
            return [float(v) for v in values]
        import torch
        import torch.distributed as dist
        t = torch.tensor([float(v) for v in values], dtype=torch.float64)
        self._call(dist.all_reduce, t, op=dist.ReduceOp.SUM, group=self.ctrl)
        return [float(v) for v in t.tolist()]

    def wait_slow(self) -> None:
        """Barrier on the long-timeout group (other ranks wait while rank 0 works)."""
        if self.enabled:
            import torch.distributed as dist
            self._call(dist.barrier, group=self.slow)

    def broadcast(self, obj: Any, src: int = 0) -> Any:
        """``obj`` of rank ``src`` on every rank (pickled; any size)."""
        if not self.enabled:
            return obj
        import torch.distributed as dist
        box = [obj]
        self._call(dist.broadcast_object_list, box, src=src, group=self.slow)
        return box[0]

    def _call(self, fn, *args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except RuntimeError as e:
            raise PeerLost(first_line(e)) from None

    # -- model ------------------------------------------------------------------------------
    def wrap(self, model, device, sync_bn: bool):
        """DistributedDataParallel around ``model`` (already on ``device``); BatchNorm
        statistics over the global batch when ``sync_bn``."""
        if not self.enabled:
            return model
        import torch
        from torch.nn.parallel import DistributedDataParallel
        if sync_bn:
            if device.type == "cuda":
                # swap the classes in place so that the state_dict keys stay those of the GNM
                for m in model.modules():
                    if type(m) is torch.nn.BatchNorm2d:
                        m.__class__ = torch.nn.SyncBatchNorm
                        m.process_group = self.train
            else:
                for m in model.modules():
                    if type(m) is torch.nn.BatchNorm2d:
                        m.__class__ = cpu_sync_batchnorm_class()
                        m.sync_group = self.ctrl
        kwargs = {"device_ids": [device.index]} if device.type == "cuda" else {}
        # buffers (running statistics) are identical everywhere with sync_bn; without it rank
        # 0's are broadcast each step, so the checkpoint holds the ones every rank uses
        return DistributedDataParallel(model, broadcast_buffers=not sync_bn,
                                       process_group=self.train, **kwargs)


def first_line(e: BaseException) -> str:
    text = str(e).strip()
    return (text.splitlines()[0] if text else type(e).__name__)[:300]


def _make_cpu_sync_bn():
    import torch
    import torch.distributed.nn.functional as dist_fn

    class CpuSyncBatchNorm2d(torch.nn.BatchNorm2d):
        """BatchNorm2d whose training statistics are those of the global batch (CPU, gloo).

        Per-channel sum and sum of squares (float64) and the count are summed over the ranks
        with a differentiable all_reduce, whose backward sums the statistics' gradients, so
        that DDP's averaged gradients equal the one-process gradient of the global batch.
        Evaluation mode uses the running statistics like BatchNorm2d. Instances are
        BatchNorm2d objects whose class was swapped (Dist.wrap): same parameters, buffers and
        state_dict keys.
        """

        sync_group = None

        def forward(self, x):
            if not self.training or self.sync_group is None:
                return super().forward(x)
            c = x.shape[1]
            s = x.sum(dim=(0, 2, 3), dtype=torch.float64)
            ss = (x * x).sum(dim=(0, 2, 3), dtype=torch.float64)
            count = torch.tensor([x.numel() // c], dtype=torch.float64)
            stats = dist_fn.all_reduce(torch.cat([s, ss, count]), group=self.sync_group)
            n = stats[2 * c]
            mean = stats[:c] / n
            var = (stats[c:2 * c] / n - mean * mean).clamp(min=0.0)
            if self.track_running_stats:
                with torch.no_grad():
                    self.num_batches_tracked.add_(1)
                    m = (1.0 / float(self.num_batches_tracked) if self.momentum is None
                         else self.momentum)
                    unbiased = var * (n / (n - 1).clamp(min=1.0))
                    self.running_mean.mul_(1 - m).add_(mean.to(x.dtype), alpha=m)
                    self.running_var.mul_(1 - m).add_(unbiased.to(x.dtype), alpha=m)
            invstd = torch.rsqrt(var + self.eps).to(x.dtype)
            mean = mean.to(x.dtype)
            scale = invstd if self.weight is None else self.weight * invstd
            shift = -mean * scale if self.bias is None else self.bias - mean * scale
            return x * scale.view(1, c, 1, 1) + shift.view(1, c, 1, 1)

    return CpuSyncBatchNorm2d


_CPU_SYNC_BN = []


def cpu_sync_batchnorm_class():
    """The CpuSyncBatchNorm2d class (built on first use: torch is imported late)."""
    if not _CPU_SYNC_BN:
        _CPU_SYNC_BN.append(_make_cpu_sync_bn())
    return _CPU_SYNC_BN[0]


class StopSignals:
    """SIGINT / SIGTERM set a flag; the training loop stops at the next step boundary (all ranks
    at the same step), writes a checkpoint and exits 130. A Ctrl-C more than FORCE_AFTER_S after
    the first stops at once. (One Ctrl-C in a terminal reaches a torchrun worker twice: from the
    terminal, then forwarded by torchrun's agent.)"""

    FORCE_AFTER_S = 3.0

    def __init__(self) -> None:
        self.flag = False
        self.first = None
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._old[sig] = signal.signal(sig, self._on_signal)
        return self

    def _on_signal(self, signum, _frame):
        import time
        now = time.monotonic()
        if self.flag and signum == signal.SIGINT and now - self.first > self.FORCE_AFTER_S:
            raise KeyboardInterrupt
        if not self.flag:
            self.first = now
        self.flag = True

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False


def hard_exit(code: int, message: Optional[str] = None) -> None:
    """Print, flush, and leave without running atexit handlers: after a lost peer, closing the
    process group or DataLoader workers can block on the dead connection."""
    if message:
        print(message, file=sys.stderr)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
