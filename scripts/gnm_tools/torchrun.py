"""torchrun with the parse of --redirects / --tee fixed for Debian 12 (torch 1.13, Python 3.11).

main() is gnm_torchrun.py's command; the bug: its docstring.
"""

import re
import sys
from typing import Optional


def _patch() -> None:
    from torch.distributed.elastic.multiprocessing import api
    Std = api.Std
    try:
        if Std.from_str("0") is not None and Std.from_str("3") is not None:
            return
    except Exception:  # noqa: BLE001 - patch below
        pass

    def from_str(cls, vm: str):
        if re.fullmatch(r"\d", vm):
            return cls(int(vm))
        if re.fullmatch(r"(\d:\d,)*\d:\d", vm):
            return {int(i): cls(int(v)) for i, v in (m.split(":") for m in vm.split(","))}
        raise ValueError(f"{vm} does not match <digit> or <digit:digit,...>")

    Std.from_str = classmethod(from_str)


def main() -> Optional[int]:
    """torch.distributed.run.main, unchanged, after the fix (where torchrun needs it)."""
    _patch()
    from torch.distributed.run import main as torchrun_main
    sys.argv[0] = "torchrun"
    return torchrun_main()
