"""The ``clip`` descriptor: transformers' ``CLIPVisionModelWithProjection``.

Each frame goes through CLIP's vision tower and visual projection (``.image_embeds``: 512-D
for ViT-B/32), is L2-normalised, and the frames' embeddings are concatenated. Any CLIP
checkpoint works, by hub id (from the Hugging Face cache) or directory
(:mod:`game_clip.loading`); a full CLIP checkpoint's text tower is ignored.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .embedding import Encoder, VisionDescriptor
from .loading import (
    CLIP_MEAN,
    CLIP_STD,
    MissingWeights,
    how_to_provide,
    image_normalisation,
    resolve_checkpoint,
)
from .runtime import cached_encoder, check_device, check_threads, configure_torch, resolve_device


class ClipEncoder(Encoder):
    """A ``CLIPVisionModelWithProjection``; the input size and embedding size are its config's."""

    def __init__(self, model: Any, mean: tuple[float, ...] = CLIP_MEAN,
                 std: tuple[float, ...] = CLIP_STD, name: str = "clip"):
        self.model = model.eval().requires_grad_(False)
        self.name = name
        self.image_size = int(model.config.image_size)
        self.dim = int(model.config.projection_dim)
        self.mean, self.std = tuple(mean), tuple(std)

    def forward(self, pixels: Any) -> Any:
        """``(N, projection_dim)`` image embeds of ``(N, 3, S, S)`` normalised pixels."""
        return self.model(pixel_values=pixels).image_embeds


@contextlib.contextmanager
def _quiet_transformers() -> Iterator[None]:
    """No load report or progress bar: a full CLIP checkpoint's text weights are expected."""
    from transformers.utils import logging as hf_logging

    verbosity, bars = hf_logging.get_verbosity(), hf_logging.is_progress_bar_enabled()
    hf_logging.set_verbosity_error()
    hf_logging.disable_progress_bar()
    try:
        yield
    finally:
        hf_logging.set_verbosity(verbosity)
        if bars:
            hf_logging.enable_progress_bar()


def load_clip(directory: Path) -> ClipEncoder:
    """The CLIP vision model with projection stored in ``directory`` (float32, eval mode).

    Raises:
        ValueError: one line, when the directory is not a CLIP checkpoint or lacks weights.
    """
    import torch
    from transformers import CLIPVisionModelWithProjection

    try:
        with _quiet_transformers():
            model, info = CLIPVisionModelWithProjection.from_pretrained(
                str(directory), local_files_only=True, dtype=torch.float32,
                output_loading_info=True,
            )
    except (OSError, ValueError, KeyError, TypeError, RuntimeError) as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{directory} is not a CLIP checkpoint: {reason}") from None
    missing = list(info.get("missing_keys", ()))
    if missing:
        raise MissingWeights(
            f"checkpoint {directory} lacks {len(missing)} weights of CLIP's vision model with "
            f"projection (e.g. {sorted(missing)[0]}); " + how_to_provide("")
        )
    mean, std = image_normalisation(directory)
    return ClipEncoder(model, mean, std, name=f"clip ({directory.name})")


def clip_descriptor(model: str, frames: int = 5, threads: int = 0, download: bool = False,
                    device: str = "auto", dtype: str = "float32",
                    batch: int = 0) -> VisionDescriptor:
    """The ``clip`` descriptor: ``frames`` x ``projection_dim`` dims, cosine.

    Args:
        model: hub id or checkpoint directory (``descriptor.model``).
        frames: frames per duel (``descriptor.frames``).
        threads: torch intra-op threads, 0 for every core (``descriptor.threads``).
        download: fetch a hub id missing from the cache (``descriptor.download``).
        device: ``auto``, ``cpu``, ``cuda`` or ``cuda:N`` (``descriptor.device``).
        dtype: ``float32``, or ``float16`` / ``bfloat16`` on CUDA (``descriptor.dtype``).
        batch: images per forward pass, 0 for the device's default (``descriptor.batch``).
    """
    if frames < 1:
        raise ValueError(f"descriptor.frames must be at least 1, got {frames}")
    check_threads(threads)
    check_device(device, dtype)
    directory = resolve_checkpoint(model, download)  # before torch: a missing model fails fast
    configure_torch(threads)
    where = resolve_device(device, dtype)
    encoder = cached_encoder(("clip", str(directory), where.device, where.dtype),
                             lambda: load_clip(directory).place(where.device, where.dtype))
    return VisionDescriptor(encoder, frames, batch)
