"""Fixtures of the game-clip tests: a tiny randomly initialised CLIP checkpoint, saved the way
users get real ones, the plugins loaded explicitly, and ``game`` run in a fresh process."""

import os
import subprocess
import sys

import pytest

#: the tiny vision tower: 2 layers, 32 x 32 input, 16-D projection
TINY_VISION = dict(image_size=32, patch_size=8, hidden_size=32, num_hidden_layers=2,
                   num_attention_heads=2, intermediate_size=64, projection_dim=16)
#: variables through which the host's environment could lend the tests a model
HF_VARS = ("GAME_CLIP_MODEL", "HF_HUB_OFFLINE", "HF_HOME", "HF_HUB_CACHE")


@pytest.fixture(scope="session")
def tiny_vision():
    """The tiny vision tower's settings (``image_size``, ``projection_dim``, ...)."""
    return dict(TINY_VISION)


@pytest.fixture(scope="session")
def tiny_clip(tmp_path_factory):
    """A full (text + vision) tiny CLIP checkpoint directory, as ``save_pretrained`` writes."""
    import torch
    from transformers import CLIPConfig, CLIPModel

    text = dict(vocab_size=64, hidden_size=16, num_hidden_layers=1, num_attention_heads=2,
                intermediate_size=32, max_position_embeddings=16, projection_dim=16,
                bos_token_id=0, eos_token_id=1, pad_token_id=1)
    # projection_dim inside vision_config too, or from_pretrained fails on a size mismatch
    config = CLIPConfig(text_config=text, vision_config=TINY_VISION,
                        projection_dim=TINY_VISION["projection_dim"])
    torch.manual_seed(0)
    directory = tmp_path_factory.mktemp("tiny-clip")
    CLIPModel(config).save_pretrained(directory)
    return directory


@pytest.fixture
def clip_plugins(game_plugins, monkeypatch):
    """Load game-blotto and game-clip only; no CLIP model from the host's environment."""
    for var in HF_VARS:
        monkeypatch.delenv(var, raising=False)
    return game_plugins("game-blotto", "game-clip")


@pytest.fixture
def torch_threads():
    """Restore torch's thread count after a test that sets it."""
    import torch

    before = torch.get_num_threads()
    yield
    torch.set_num_threads(before)


@pytest.fixture
def run_game():
    """``python -m game ARGS`` in a fresh process, as a user runs it, with a clean HF env."""

    def run(*args, env=None):
        full = {k: v for k, v in os.environ.items() if k not in HF_VARS}
        full["GAME_LOAD_PLUGINS"] = "game-blotto,game-clip"
        full.update(env or {})
        return subprocess.run([sys.executable, "-m", "game", *map(str, args)], env=full,
                              capture_output=True, text=True, timeout=600)

    return run
