"""Finding CLIP weights: a local directory, or a hub id in the Hugging Face cache.

``descriptor.model`` (default: ``$GAME_CLIP_MODEL``, else ``openai/clip-vit-base-patch32``)
names the checkpoint:

1. an existing directory (``save_pretrained``'s or ``hf download --local-dir``'s output) is
   loaded from;
2. otherwise a hub id (``org/name``) is looked up in the Hugging Face cache (``HF_HUB_CACHE``,
   ``HF_HOME``; default ``~/.cache/huggingface/hub``), without any network access;
3. only with ``descriptor.download=true`` is a missing hub id fetched from the hub (the
   configs and the weights, not the TensorFlow or Flax copies).

Anything else raises :class:`MissingWeights`: one line saying how to provide the weights.
All of this runs in the descriptor's factory, so a run without weights stops with
``Error: ...`` before anything is written, within a second: the cache is read through
``huggingface_hub`` alone (neither torch nor transformers is imported before the weights are
found), and nothing waits on a network that is not there.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from . import DEFAULT_MODEL, MODEL_ENV

#: a hub repository id: ``name`` or ``org/name``
HUB_ID = re.compile(r"^[A-Za-z0-9][\w.-]*(/[A-Za-z0-9][\w.-]*)?$")
WEIGHT_FILES = ("model.safetensors", "model.safetensors.index.json", "pytorch_model.bin",
                "pytorch_model.bin.index.json")
#: CLIP's image normalisation (openai/clip-vit-base-patch32's preprocessor_config.json)
CLIP_MEAN = (0.48145466, 0.4578275, 0.40821073)
CLIP_STD = (0.26862954, 0.26130258, 0.27577711)


class MissingWeights(ValueError):
    """The CLIP weights are not on this machine; the message (one line) says how to get them."""


def how_to_provide(model: str) -> str:
    """The remedy part of a :class:`MissingWeights` message."""
    hub_id = model if _is_hub_id(model) else DEFAULT_MODEL
    return (
        f"on a machine with hub access run `hf download {hub_id} --local-dir DIR` (or "
        "save_pretrained(DIR)), copy DIR here and point --set descriptor.model=DIR or "
        f"{MODEL_ENV}=DIR at it (where the hub is reachable, --set descriptor.download=true "
        "fetches it); or use the offline VEM: --descriptor efficientnet-lite0"
    )


def _is_hub_id(text: str) -> bool:
    return bool(HUB_ID.match(text)) and not text.startswith(".")


def _has_weights(directory: Path) -> bool:
    return any((directory / name).is_file() for name in WEIGHT_FILES)


def resolve_checkpoint(model: str, download: bool = False) -> Path:
    """The local directory that holds checkpoint ``model`` (see the module docstring).

    Raises:
        MissingWeights: the directory does not exist or holds no weights, or the hub id is
            not in the cache (and ``download`` is false, or the download failed).
    """
    text = model.strip()
    if not text:
        raise MissingWeights("descriptor.model is empty; " + how_to_provide(DEFAULT_MODEL))
    path = Path(text).expanduser()
    if path.is_dir():
        if not (path / "config.json").is_file() or not _has_weights(path):
            raise MissingWeights(
                f"directory {text} holds no CLIP checkpoint (config.json and model.safetensors "
                f"or pytorch_model.bin); " + how_to_provide(DEFAULT_MODEL)
            )
        return path.resolve()
    if path.exists():
        raise MissingWeights(f"{text} is a file, not a checkpoint directory; "
                             + how_to_provide(DEFAULT_MODEL))
    if not _is_hub_id(text):
        raise MissingWeights(f"CLIP directory {text} does not exist; "
                             + how_to_provide(DEFAULT_MODEL))
    return _from_hub_cache(text, download)


def _from_hub_cache(repo_id: str, download: bool) -> Path:
    from huggingface_hub import constants, snapshot_download

    where = f"the Hugging Face cache ({constants.HF_HUB_CACHE})"
    try:
        snapshot = Path(snapshot_download(repo_id, local_files_only=True))
    except Exception:  # LocalEntryNotFoundError, or a cache entry that cannot be read
        snapshot = None
    if snapshot is not None and _has_weights(snapshot) and (snapshot / "config.json").is_file():
        return snapshot
    if not download:
        raise MissingWeights(
            f"CLIP weights {repo_id!r} are neither a local directory nor in {where}; "
            + how_to_provide(repo_id)
        )
    try:
        # configs and the torch weights only: the repos also hold TensorFlow and Flax copies
        snapshot = Path(snapshot_download(repo_id, allow_patterns=["*.json", "model*.safetensors"]))
        if not _has_weights(snapshot):
            snapshot = Path(snapshot_download(repo_id, allow_patterns=["*.json",
                                                                       "pytorch_model*.bin"]))
    except Exception as exc:  # no network, unknown repo, gated repo, ...
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise MissingWeights(
            f"could not download CLIP weights {repo_id!r} ({reason}); " + how_to_provide(repo_id)
        ) from None
    if not _has_weights(snapshot):
        raise MissingWeights(f"hub repository {repo_id!r} has no torch weights; "
                             + how_to_provide(DEFAULT_MODEL))
    return snapshot


def image_normalisation(directory: Path) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``(mean, std)`` from the checkpoint's ``preprocessor_config.json``, else CLIP's."""
    try:
        config = json.loads((directory / "preprocessor_config.json").read_text())
        mean = tuple(float(v) for v in config["image_mean"])
        std = tuple(float(v) for v in config["image_std"])
    except (OSError, ValueError, KeyError, TypeError):
        return CLIP_MEAN, CLIP_STD
    if len(mean) != 3 or len(std) != 3 or min(std) <= 0:
        return CLIP_MEAN, CLIP_STD
    return mean, std
