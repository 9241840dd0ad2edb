"""Throughput of the VEM descriptors against their bare models' forward passes.

For CLIP ViT-B/32 and EfficientNet-Lite0, at 5 and 32 images per call, the benchmark times
the bare model's forward pass on ready 224 x 224 pixel tensors (``Encoder.forward`` under
``torch.inference_mode``: CLIP's vision tower and projection, EfficientNet's trunk and
pooling) and the descriptor's ``describe`` on uint8 frames as a renderer gives them (resize,
normalisation, forward pass, per-frame L2 normalisation, concatenation, numpy). Calls are
interleaved in ``--repeats`` pairs (bare, descriptor, bare, ...) so both see the same load;
images/s are the best call of each, and ``ratio`` (descriptor throughput over bare) is the
median over the pairs, which a burst of load from other processes moves least. Target:
ratio >= 90 %. ``prep ms`` is the preprocessing alone (resize and normalisation), best of
``--repeats`` calls: the part of the overhead that grows with the frames.

CLIP's real weights are used when the loader finds them (``$GAME_CLIP_MODEL`` or the HF
cache); otherwise a randomly initialised ViT-B/32 of the same architecture, which costs the
same: the benchmark says which.

``--device`` (``auto``, ``cpu``, ``cuda``, ``cuda:N``: as ``descriptor.device``) and
``--dtype`` choose where the models run; the device is printed first, and on the CPU the
benchmark says when no GPU was available. On CUDA it also measures 256 and 1024 images per
call (the descriptor's CUDA default of 256 images per pass) and synchronises the device around
each timed call; preprocessing stays on the CPU, so ``prep ms`` is part of the descriptor's
time on either device.

    python benchmarks/vem.py [--device auto] [--dtype float32] [--threads N] [--repeats R]
                             [--frame-size S]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import game_clip  # sets OMP_WAIT_POLICY=PASSIVE before torch loads  # noqa: I001
import numpy as np
from game_clip.clip import load_clip
from game_clip.efficientnet import load_efficientnet_lite0
from game_clip.embedding import Encoder, VisionDescriptor, preprocess
from game_clip.loading import MissingWeights, resolve_checkpoint
from game_clip.runtime import DTYPES, Placement, configure_torch, resolve_device

#: (images per call, as duels x frames per duel)
LAYOUTS = {5: (1, 5), 32: (8, 4)}
#: on CUDA, also the batches a GPU is for
CUDA_LAYOUTS = {**LAYOUTS, 256: (64, 4), 1024: (256, 4)}
TARGET = 0.90


def clip_encoder() -> tuple[Encoder, str]:
    """The real CLIP when the loader finds it, else a random ViT-B/32 of the same shape."""
    model = game_clip.default_model()
    try:
        directory = resolve_checkpoint(model)
    except MissingWeights:
        import torch
        from game_clip.clip import ClipEncoder
        from transformers import CLIPVisionConfig, CLIPVisionModelWithProjection

        torch.manual_seed(0)
        # CLIPVisionConfig's defaults are ViT-B/32: 12 layers, width 768, patch 32, 224 px
        config = CLIPVisionConfig(projection_dim=512)
        return (ClipEncoder(CLIPVisionModelWithProjection(config)),
                f"randomly initialised ViT-B/32 ({model!r} not found; same architecture)")
    return load_clip(directory), f"real weights from {directory}"


def timed(fn, sync=lambda: None) -> float:
    """Seconds one call of ``fn`` takes (``sync``: wait for the device before and after)."""
    sync()
    t0 = time.perf_counter()
    fn()
    sync()
    return time.perf_counter() - t0


def measure(encoder: Encoder, images: int, repeats: int, frame_size: int,
            layouts: dict[int, tuple[int, int]] = LAYOUTS) -> tuple[float, float, float, float]:
    """Best images/s of the bare forward pass and of the descriptor, the median ratio of
    adjacent (bare, descriptor) pairs, and the best preprocessing time alone (ms per call)."""
    import torch

    duels, frames = layouts[images]
    descriptor = VisionDescriptor(encoder, frames)  # batch: the device's default
    rng = np.random.default_rng(0)
    video = rng.integers(0, 256, (duels, frames, frame_size, frame_size, 3), np.uint8)
    pixels = torch.randn(images, 3, encoder.image_size, encoder.image_size,
                         device=encoder.device, dtype=getattr(torch, encoder.dtype))
    cuda = encoder.device.startswith("cuda")
    sync = (lambda: torch.cuda.synchronize(encoder.device)) if cuda else (lambda: None)
    if encoder.channels_last:  # the layout the model runs in, as the descriptor makes it
        pixels = pixels.contiguous(memory_format=torch.channels_last)

    def bare():
        with torch.inference_mode():
            encoder.forward(pixels)

    def describe():
        descriptor.describe([None] * duels, video)

    def prep():
        preprocess(video.reshape(images, frame_size, frame_size, 3), encoder)

    bare()
    describe()  # warm-up: first-call allocations, kernel selection
    pairs = [(timed(bare, sync), timed(describe, sync)) for _ in range(repeats)]
    prep_s = min(timed(prep) for _ in range(repeats))
    ratio = statistics.median(b / d for b, d in pairs)
    return (images / min(b for b, _ in pairs), images / min(d for _, d in pairs), ratio,
            1000 * prep_s)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=0, help="torch threads (0: every core)")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--frame-size", type=int, default=64, help="rendered frames' side")
    parser.add_argument("--device", default="auto", help="auto, cpu, cuda or cuda:N")
    parser.add_argument("--dtype", default="float32", choices=DTYPES)
    args = parser.parse_args()
    import torch

    threads = configure_torch(args.threads)
    try:
        where: Placement = resolve_device(args.device, args.dtype)
    except ValueError as exc:
        raise SystemExit(f"Error: {exc}") from None
    if where.cuda:
        layouts = CUDA_LAYOUTS
        print(f"device: {where.device} ({torch.cuda.get_device_name(where.device)}), "
              f"{where.dtype}; descriptor batch 256 images per pass")
    else:
        layouts = LAYOUTS
        gpu = ("" if torch.cuda.is_available() else
               f"; no GPU available: torch {torch.__version__} sees no CUDA device, so there "
               "is no GPU figure")
        print(f"device: cpu, {where.dtype}{gpu}")
    clip, source = clip_encoder()
    clip.place(where.device, where.dtype)
    print(f"torch {torch.__version__}, {threads} threads, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}, {os.cpu_count()} cores "
          f"({platform.processor() or platform.machine()})")
    print(f"CLIP ViT-B/32: {source}")
    print(f"frames {args.frame_size}x{args.frame_size} uint8 -> 224x224; best of "
          f"{args.repeats} interleaved calls; ratio: median of the {args.repeats} pairs")
    print(f"{'model':<18} {'images/call':>11} {'duels x frames':>14} {'bare img/s':>10} "
          f"{'descriptor img/s':>16} {'ratio':>6} {'prep ms':>7}  target >= {TARGET:.0%}")
    worst = 1.0
    effnet = load_efficientnet_lite0().place(where.device, where.dtype)
    for name, encoder in (("CLIP ViT-B/32", clip), ("EfficientNet-Lite0", effnet)):
        for images in layouts:
            bare, desc, ratio, prep_ms = measure(encoder, images, args.repeats,
                                                 args.frame_size, layouts)
            worst = min(worst, ratio)
            duels, frames = layouts[images]
            print(f"{name:<18} {images:>11} {f'{duels} x {frames}':>14} {bare:>10.1f} "
                  f"{desc:>16.1f} {ratio:>6.1%} {prep_ms:>7.1f}  "
                  f"{'met' if ratio >= TARGET else 'NOT met'}")
    print(f"worst descriptor/bare ratio: {worst:.1%}")


if __name__ == "__main__":
    main()
