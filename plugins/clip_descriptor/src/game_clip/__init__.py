"""game-clip: vision embedding model (VEM) descriptors for GAME.

The paper's second contribution: a VEM turns a few frames of a duel's video into its
behaviour, so no handcrafted descriptor is needed. Two descriptors, for any domain with a
renderer:

- ``clip``: the vision tower of a CLIP checkpoint (default ``openai/clip-vit-base-patch32``),
  from a local directory or the Hugging Face cache (:mod:`game_clip.loading`);
- ``efficientnet-lite0``: ImageNet EfficientNet-Lite0, whose weights ship inside a PyPI wheel,
  so it works on a machine that cannot reach any model hub.

Both embed ``frames`` frames per duel (evenly spaced, ending at the last step), L2-normalise
each frame's embedding, concatenate them, and compare behaviours by cosine
(:mod:`game_clip.embedding`). Nothing heavy is imported here: torch and transformers load
when a descriptor is built.
"""

from __future__ import annotations

import os
import sys

from game import Option, hookimpl

__version__ = "0.1.0"

#: The environment variable that sets the default of ``descriptor.model``.
MODEL_ENV = "GAME_CLIP_MODEL"
DEFAULT_MODEL = "openai/clip-vit-base-patch32"

# OpenMP reads its wait policy once, when torch loads libgomp. With the default (active)
# policy, torch's idle threads spin and steal the cores that evaluation workers need, and
# torch itself slowed 10-40x on 2 cores when another process used one. Plugins load before
# any descriptor is built, so this usually comes first; an explicit setting is respected.
TORCH_WAS_IMPORTED = "torch" in sys.modules
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def default_model() -> str:
    """``$GAME_CLIP_MODEL`` when set, else ``openai/clip-vit-base-patch32``."""
    return os.environ.get(MODEL_ENV, "").strip() or DEFAULT_MODEL


def _clip(**options):
    from .clip import clip_descriptor

    return clip_descriptor(**options)


def _efficientnet(**options):
    from .efficientnet import efficientnet_lite0_descriptor

    return efficientnet_lite0_descriptor(**options)


#: frames per duel (each a 512- or 1280-D embedding), and torch threads (0: every core)
FRAMES = Option(5, min=1, max=100, help="frames embedded per duel")
THREADS = Option(0, min=0, max=1024, help="torch intra-op threads, 0 for every core")
#: where the model runs, its precision, and images per forward pass (game_clip.runtime)
DEVICE = Option("auto", help="auto (CUDA when torch sees one, else the CPU), cpu, cuda or "
                             "cuda:N")
DTYPE = Option("float32", choices=("float32", "float16", "bfloat16"),
               help="the model's precision; float16 and bfloat16 on CUDA only")
BATCH = Option(0, min=0, max=65536,
               help="images per forward pass, 0 for the device's default (CPU: 64 CLIP, "
                    "32 EfficientNet-Lite0; CUDA: 256)")


@hookimpl
def register_descriptors(register):
    """CLIP (local or cached weights) and the offline EfficientNet-Lite0 VEM."""
    register(
        "clip",
        _clip,
        # the default is read when plugins load, so a run store records the model it used
        options={"model": default_model(), "frames": FRAMES, "threads": THREADS,
                 "download": False, "device": DEVICE, "dtype": DTYPE, "batch": BATCH},
        help=f"CLIP image embeddings of frames (model: hub id or directory; ${MODEL_ENV})",
    )
    register(
        "efficientnet-lite0",
        _efficientnet,
        options={"frames": FRAMES, "threads": THREADS, "device": DEVICE, "dtype": DTYPE,
                 "batch": BATCH},
        help="ImageNet EfficientNet-Lite0 pooled features of frames (weights ship in a wheel)",
    )
