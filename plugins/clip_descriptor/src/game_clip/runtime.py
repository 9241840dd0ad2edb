"""Where the VEM runs, with deliberate threads and memory settings.

The core decides where a descriptor runs (its key ``describe_where``): with ``main`` the
model runs in the main process on the frames the executor returns, with ``workers`` (the
``auto`` choice for a frame descriptor on more than one worker) each evaluation worker
builds its own copy from the descriptor's factory and options (the weights are loaded there,
never pickled; each copy costs its memory: hundreds of MB for CLIP ViT-B/32) and embeds the
duels it played. Either way the model is called on chunks of ``describe_chunk`` duels of a
batch, forward passes of at most ``descriptor.batch`` images each. In the main process the
loop waits for the executor and then for the descriptor, so while the model runs the
evaluation workers are idle and the model may use every core. Three settings make this
cheap on a small machine:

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

Which device (:func:`resolve_device`): ``descriptor.device`` is ``auto`` (the default: the
first CUDA device when torch sees one, else the CPU, said once per process in one log line on
stderr), ``cpu``, ``cuda`` (``cuda:0``) or ``cuda:N``. A CUDA device torch does not see is a
one-line error when the descriptor is built, before anything is written. ``descriptor.dtype``
(``float32``; ``float16`` or ``bfloat16`` on CUDA only, refused on the CPU rather than
silently run in float32, since CPUs gain nothing from them here) is the model's and its
input's precision; the embeddings are normalised in float32. ``descriptor.batch`` is the most
images per forward pass (0: the device's default, :func:`default_batch`). A model is loaded
once per process for each (model, device, dtype) (:func:`cached_encoder`).
"""

from __future__ import annotations

import ctypes
import logging
import os
import re
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_allocator_tuned = False

#: what ``descriptor.device`` accepts
DEVICE_PATTERN = re.compile(r"^(auto|cpu|cuda(:[0-9]+)?)$")
#: what ``descriptor.dtype`` accepts; all but float32 need CUDA
DTYPES = ("float32", "float16", "bfloat16")
#: images per forward pass on a CUDA device when ``descriptor.batch`` is 0
CUDA_BATCH = 256
#: the one line ``descriptor.device=auto`` logs when it falls back to the CPU
AUTO_CPU_LINE = ("game-clip: torch sees no CUDA device, so the VEM runs on the CPU "
                 "(descriptor.device=auto; --set descriptor.device=cpu chooses it without "
                 "this line)")
log = logging.getLogger("game_clip")
_said_cpu = False
#: (model kind, source, device, dtype) -> the loaded encoder, shared by every descriptor
_MODELS: dict[tuple[str, ...], Any] = {}


@dataclass(frozen=True)
class Placement:
    """Where a VEM runs: ``device`` (``cpu`` or ``cuda:N``) and ``dtype`` (of :data:`DTYPES`)."""

    device: str = "cpu"
    dtype: str = "float32"

    @property
    def cuda(self) -> bool:
        """True on a CUDA device."""
        return self.device.startswith("cuda")


def check_device(device: str, dtype: str) -> None:
    """Raise ValueError (one line) for a ``descriptor.device`` or ``dtype`` not written right.

    Needs no torch, so a misspelled option fails before anything loads.
    """
    if not DEVICE_PATTERN.match(device):
        raise ValueError(f"descriptor.device must be auto, cpu, cuda or cuda:N, got {device!r}")
    if dtype not in DTYPES:
        raise ValueError(f"descriptor.dtype must be one of {', '.join(DTYPES)}, got {dtype!r}")


def _no_cuda_reason(torch: Any) -> str:
    if torch.version.cuda is None:
        return f"torch {torch.__version__} is a CPU-only build"
    return f"torch {torch.__version__} is built for CUDA {torch.version.cuda} but sees no GPU"


def resolve_device(device: str = "auto", dtype: str = "float32") -> Placement:
    """The device and dtype a VEM runs on, for ``descriptor.device`` and ``descriptor.dtype``.

    ``auto`` is ``cuda:0`` when ``torch.cuda.is_available()``, else ``cpu``, logged once per
    process (:data:`AUTO_CPU_LINE`, a warning of the ``game_clip`` logger: on stderr unless
    logging is configured otherwise); ``cuda`` is ``cuda:0``.

    Raises:
        ValueError: one line: a malformed option, a CUDA device torch does not see, or a
            half-precision dtype on the CPU.
    """
    global _said_cpu
    check_device(device, dtype)
    import torch

    available = bool(torch.cuda.is_available())
    if device == "auto":
        chosen = "cuda:0" if available else "cpu"
    elif device.startswith("cuda"):
        if not available:
            raise ValueError(
                f"descriptor.device={device} but {_no_cuda_reason(torch)}; use --set "
                "descriptor.device=cpu, or install a CUDA build of torch (pytorch.org's "
                "instructions for your CUDA version)"
            )
        index = int(device.partition(":")[2] or 0)
        count = int(torch.cuda.device_count())
        if index >= count:
            raise ValueError(
                f"descriptor.device={device} but torch sees {count} CUDA device"
                f"{'s' if count != 1 else ''} (cuda:0 to cuda:{count - 1}); use one of them, "
                "or --set descriptor.device=cpu"
            )
        chosen = f"cuda:{index}"
    else:
        chosen = "cpu"
    if chosen == "cpu" and dtype != "float32":
        why = "found no CUDA device" if device == "auto" else "is the CPU"
        raise ValueError(
            f"descriptor.dtype={dtype} needs a CUDA device, and descriptor.device={device} "
            f"{why}; use --set descriptor.dtype=float32 on the CPU"
        )
    if dtype == "bfloat16" and not torch.cuda.is_bf16_supported():
        raise ValueError(f"descriptor.dtype=bfloat16 is not supported by {chosen}; use "
                         "--set descriptor.dtype=float16")
    if device == "auto" and chosen == "cpu" and not _said_cpu:
        _said_cpu = True
        log.warning(AUTO_CPU_LINE)
    return Placement(chosen, dtype)


def default_batch(device: str, cpu_batch: int) -> int:
    """Images per forward pass when ``descriptor.batch`` is 0: :data:`CUDA_BATCH` on CUDA,
    else the model's own ``cpu_batch`` (``Encoder.max_batch``: 64 for CLIP, 32 for
    EfficientNet-Lite0, to bound CPU memory)."""
    return CUDA_BATCH if device.startswith("cuda") else cpu_batch


def cached_encoder(key: tuple[str, ...], load: Callable[[], Any]) -> Any:
    """The encoder loaded for ``key`` (model kind, source, device, dtype), ``load()`` once."""
    encoder = _MODELS.get(key)
    if encoder is None:
        encoder = _MODELS[key] = load()
    return encoder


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
