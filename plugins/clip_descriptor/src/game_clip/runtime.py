"""Where the VEM runs: the main process, with deliberate threads and memory settings.

A descriptor runs in the main process, once per batch of outcomes (the core's
``batch_size``, default 64), after the executor has returned that batch: batched forward
passes over all of the batch's frames (at most ``Encoder.max_batch`` images each). The
coevolution loop waits for the executor and then for the descriptor, so while the model runs
the evaluation workers are idle and the model may use every core; while the workers run, the
model is idle. The model is never sent to the workers: each would need its own copy
(hundreds of MB for CLIP ViT-B/32), and batching a whole batch of outcomes is what makes it
fast. Three settings make the alternation cheap on a small machine:

- ``OMP_WAIT_POLICY=PASSIVE`` (set when the plugin loads, see :mod:`game_clip`): idle torch
  threads sleep instead of spinning, so they leave the cores to the workers (with the active
  policy, 2 torch threads ran 2-3x slower here while another process used a core);
- ``descriptor.threads``: torch's intra-op threads (0, the default: every core this process
  may use); one inter-op thread, since a forward pass has no independent operators to
  overlap;
- glibc's allocator keeps freed memory for reuse (``mallopt``): torch's CPU tensors for a
  batch of 224 x 224 images are tens to hundreds of MB each, which glibc otherwise maps and
  unmaps for every layer; the page faults took more than half of EfficientNet-Lite0's time
  here (15 s of system time against 13 s of user time). The price: the process keeps its
  peak memory (about 1.5 GB for EfficientNet-Lite0 at 32 images per pass).
"""

from __future__ import annotations

import ctypes
import os
import sys
import warnings

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_allocator_tuned = False


def usable_cores() -> int:
    """The number of cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def check_threads(threads: int) -> None:
    """Raise ValueError (one line) for a negative ``descriptor.threads``."""
    if threads < 0:
        raise ValueError(f"descriptor.threads must be 0 (every core) or more, got {threads}")


def keep_freed_memory() -> bool:
    """Ask glibc to keep large freed blocks for reuse; False where that is not glibc."""
    global _allocator_tuned
    if _allocator_tuned:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
        ok = libc.mallopt(_M_MMAP_THRESHOLD, 1 << 30) == 1
        ok = libc.mallopt(_M_TRIM_THRESHOLD, 1 << 30) == 1 and ok
    except (OSError, AttributeError):  # musl, or no libc.so.6
        return False
    _allocator_tuned = ok
    return ok


def configure_torch(threads: int) -> int:
    """Import torch, set its thread counts and the allocator; returns the intra-op threads.

    Args:
        threads: intra-op threads; 0 for every usable core.
    """
    from . import TORCH_WAS_IMPORTED

    if TORCH_WAS_IMPORTED and os.environ.get("OMP_WAIT_POLICY", "").upper() != "PASSIVE":
        warnings.warn(
            "torch was imported before game_clip could set OMP_WAIT_POLICY=PASSIVE; set it in "
            "the environment, or torch may slow down when evaluation workers share its cores",
            RuntimeWarning,
            stacklevel=2,
        )
    import torch

    n = threads if threads > 0 else usable_cores()
    torch.set_num_threads(n)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:  # settable only once, before torch's first parallel work
        pass
    keep_freed_memory()
    return n
