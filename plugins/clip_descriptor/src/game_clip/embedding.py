"""Frames to behaviours: preprocessing, one batched forward pass, per-frame normalisation.

Following the paper (section "Using a VEM for behavior space"): a duel's behaviour is the
concatenation of the embeddings of ``f`` of its frames, each L2-normalised, compared by
cosine. The paper writes each embedding as ``E_i in [-1, 1]^256``, but CLIP ViT-B/32, the
model it uses, projects to 512 dimensions, and its behaviours are 2560-D, i.e. 5 x 512: we
take the model's own projection (512 for ViT-B/32, 5 x 512 = 2560 with the default 5 frames).
A unit vector's components lie in [-1, 1], as the paper says.

Preprocessing is plain torch (no torchvision, no image processor): uint8 RGB, bilinear
resize to the model's square input size without a crop (a non-square frame is squashed;
antialiased when shrinking; in uint8, as PIL resizes for CLIP's own processor), then
``(x / 255 - mean) / std`` per channel.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from game import Descriptor, Outcome

from .runtime import default_batch


class Encoder:
    """A vision model that embeds preprocessed images (subclasses wrap one model).

    Attributes:
        name: what the model is, for messages and benchmarks.
        image_size: the square input size the model expects.
        mean, std: per-channel normalisation, in [0, 1] units.
        dim: the embedding size of one image.
        max_batch: the most images per forward pass on the CPU unless ``descriptor.batch``
            says otherwise: larger batches gain little on a CPU and cost memory
            (EfficientNet-Lite0 holds ~50 MB of activations per image).
        channels_last: the model runs in channels-last layout (convolutional networks run
            faster so on CPUs), so the pixels are made in that layout.
        model: the torch module.
        device, dtype: where the model's weights are (``cpu`` or ``cuda:N``) and their
            precision (``float32``, ``float16``, ``bfloat16``); set by :meth:`place`.
    """

    name: str = ""
    image_size: int = 224
    mean: tuple[float, float, float] = (0.5, 0.5, 0.5)
    std: tuple[float, float, float] = (0.5, 0.5, 0.5)
    dim: int = 0
    max_batch: int = 64
    channels_last: bool = False
    model: Any = None
    device: str = "cpu"
    dtype: str = "float32"

    def place(self, device: str, dtype: str) -> Encoder:
        """Move the model to ``device`` in ``dtype`` (a no-op for the CPU in float32)."""
        import torch

        if (device, dtype) != (self.device, self.dtype):
            self.model = self.model.to(device=torch.device(device), dtype=getattr(torch, dtype))
            self.device, self.dtype = device, dtype
        return self

    def forward(self, pixels: Any) -> Any:
        """``(N, dim)`` float tensor of embeddings of ``pixels`` ``(N, 3, S, S)``."""
        raise NotImplementedError


def preprocess(images: np.ndarray, encoder: Encoder) -> Any:
    """``(N, H, W, 3)`` uint8 images as the ``(N, 3, S, S)`` float32 tensor the model reads."""
    import torch
    from torch.nn import functional as F

    if images.ndim != 4 or images.shape[-1] != 3:
        raise ValueError(f"expected (N, H, W, 3) RGB images, got shape {images.shape}")
    size = encoder.image_size
    # (N, 3, H, W) as a channels-last view of the frames: no copy
    x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2)
    if images.shape[1:3] != (size, size):
        # resized in uint8, as PIL does for CLIP's own processor: torch's uint8 channels-last
        # kernel is ~10x faster than float's; antialiasing only acts when shrinking
        x = F.interpolate(x, size=(size, size), mode="bilinear", align_corners=False,
                          antialias=True)
    std = torch.tensor(encoder.std, dtype=torch.float32).view(1, 3, 1, 1)
    mean = torch.tensor(encoder.mean, dtype=torch.float32).view(1, 3, 1, 1)
    layout = torch.channels_last if encoder.channels_last else torch.contiguous_format
    out = torch.empty((len(images), 3, size, size), dtype=torch.float32, memory_format=layout)
    # x * (1 / (255 std)) - mean / std, in one pass from uint8 to float
    return torch.addcmul(-mean / std, x, 1.0 / (255.0 * std), out=out)


def embed(images: np.ndarray, encoder: Encoder, batch: int = 0) -> np.ndarray:
    """``(N, dim)`` float32 unit-norm embeddings of ``(N, H, W, 3)`` uint8 images.

    Batched: ``ceil(N / batch)`` forward passes (``batch`` 0: ``encoder.max_batch``), each
    preprocessed on the CPU just before it runs and moved to the encoder's device and dtype,
    so at most one chunk of pixels is alive at a time. Normalised in float32.
    """
    import torch
    from torch.nn import functional as F

    out = np.empty((len(images), encoder.dim), np.float32)
    step = max(1, batch or encoder.max_batch)
    device, dtype = torch.device(encoder.device), getattr(torch, encoder.dtype)
    with torch.inference_mode():
        for start in range(0, len(images), step):
            pixels = preprocess(images[start : start + step], encoder).to(device, dtype)
            chunk = F.normalize(encoder.forward(pixels).float(), dim=-1)
            out[start : start + step] = chunk.cpu().numpy()
    return out


class VisionDescriptor(Descriptor):
    """``frames`` frames of each duel through ``encoder``, each unit-norm, concatenated.

    Batch semantics: all ``batch x frames`` frames of a call (the core calls it once per
    batch of valid outcomes, whatever the number of workers) go through the model in passes
    of at most ``batch`` images (``descriptor.batch``; 0: the device's default,
    :func:`~game_clip.runtime.default_batch`), on the encoder's device and dtype; the result
    does not depend on how outcomes are grouped into calls or passes beyond float rounding
    (differences of ~1e-6
    between batch compositions and thread counts in float32, so a run is bitwise
    reproducible for the same ``batch_size``, ``descriptor.batch``, ``descriptor.threads``,
    device, torch build and machine).

    Bounds [-1, 1] in every dimension: each frame's embedding has unit norm, so none of its
    numbers is larger than 1 in size; clipped, not invalid, outside them (only the rounding of
    the normalisation can pass them).
    """

    metric = "cosine"
    needs: frozenset[str] = frozenset()
    out_of_bounds = "clip"

    def __init__(self, encoder: Encoder, frames: int = 5, batch: int = 0):
        if frames < 1:
            raise ValueError(f"descriptor.frames must be at least 1, got {frames}")
        if batch < 0:
            raise ValueError(f"descriptor.batch must be 0 (the device's default) or more, "
                             f"got {batch}")
        self.encoder = encoder
        self.batch = batch or default_batch(encoder.device, encoder.max_batch)
        self.n_frames = frames
        self.dim = frames * encoder.dim
        self.bounds = ((-1.0, 1.0),) * self.dim

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, frames * encoder.dim)`` float32 from ``(batch, frames, H, W, 3)`` uint8."""
        if frames is None:
            raise ValueError(f"the {self.encoder.name} descriptor needs frames")
        frames = np.asarray(frames)
        if frames.ndim != 5 or frames.shape[:2] != (len(outcomes), self.n_frames):
            raise ValueError(
                f"expected frames of shape ({len(outcomes)}, {self.n_frames}, H, W, 3), "
                f"got {frames.shape}"
            )
        if frames.dtype != np.uint8:
            raise ValueError(f"expected uint8 frames, got {frames.dtype}")
        b, f = frames.shape[:2]
        flat = embed(frames.reshape(b * f, *frames.shape[2:]), self.encoder, self.batch)
        return flat.reshape(b, f * self.encoder.dim)
