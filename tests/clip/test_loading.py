"""Where CLIP weights come from: a directory, the environment variable, the Hugging Face cache;
and the one-line message when they are nowhere."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from game.config import ConfigError, build, resolve

RUN = ["run", "--plugin", "blotto", "--descriptor", "clip", "--executor", "serial", "--quiet"]
TINY_BUDGET = ["--set", "n_gen=1", "--set", "n_task=3", "--set", "n_cell=2", "--set", "budget=12",
               "--set", "n_init=4", "--set", "batch_size=8"]


def _descriptor(**options):
    return build(resolve("blotto", overrides={"components": {"descriptor": "clip"},
                                              "descriptor": options})).descriptor


def test_both_descriptors_are_registered_with_their_options(clip_plugins):
    clip = clip_plugins.get("descriptors", "clip")
    assert clip.options == {"model": "openai/clip-vit-base-patch32", "frames": 5, "threads": 0,
                            "download": False, "device": "auto", "dtype": "float32",
                            "batch": 0}
    assert clip.plugin == "clip"
    effnet = clip_plugins.get("descriptors", "efficientnet-lite0")
    assert effnet.options == {"frames": 5, "threads": 0, "device": "auto", "dtype": "float32",
                              "batch": 0}


def test_a_checkpoint_directory_loads_through_the_registered_factory(clip_plugins, tiny_clip,
                                                                     tiny_vision):
    d = _descriptor(model=str(tiny_clip), frames=3)
    assert (d.n_frames, d.dim, d.metric, d.needs) == (
        3, 3 * tiny_vision["projection_dim"], "cosine", frozenset())
    assert d.encoder.image_size == tiny_vision["image_size"]
    assert d.encoder.model.training is False


def test_the_environment_variable_sets_the_default_model(game_plugins, monkeypatch, tiny_clip,
                                                         tiny_vision):
    monkeypatch.setenv("GAME_CLIP_MODEL", str(tiny_clip))
    reg = game_plugins("game-blotto", "game-clip")
    assert reg.get("descriptors", "clip").options["model"] == str(tiny_clip)
    config = resolve("blotto", overrides={"components": {"descriptor": "clip"}})
    assert config.descriptor["model"] == str(tiny_clip)  # the run store records the model used
    assert build(config).descriptor.dim == 5 * tiny_vision["projection_dim"]


def test_a_vision_only_checkpoint_loads_too(clip_plugins, tiny_clip, tmp_path):
    from transformers import CLIPVisionModelWithProjection

    full = _descriptor(model=str(tiny_clip), frames=1)
    CLIPVisionModelWithProjection.from_pretrained(tiny_clip).save_pretrained(tmp_path / "vision")
    alone = _descriptor(model=str(tmp_path / "vision"), frames=1)
    frames = np.random.default_rng(0).integers(0, 256, (2, 1, 32, 32, 3), dtype=np.uint8)
    np.testing.assert_allclose(alone.describe([None, None], frames),
                               full.describe([None, None], frames), atol=1e-6)


def test_a_checkpoint_without_the_projection_is_refused_not_randomly_completed(
        clip_plugins, tiny_clip, tmp_path):
    from transformers import CLIPVisionModel

    CLIPVisionModel.from_pretrained(tiny_clip).save_pretrained(tmp_path / "no-projection")
    with pytest.raises(ConfigError, match=r"lacks 1 weights .*visual_projection.weight"):
        _descriptor(model=str(tmp_path / "no-projection"))


def test_the_checkpoint_normalisation_is_used_when_it_has_one(clip_plugins, tiny_clip, tmp_path):
    shutil.copytree(tiny_clip, tmp_path / "ckpt")
    (tmp_path / "ckpt" / "preprocessor_config.json").write_text(
        json.dumps({"image_mean": [0.5, 0.5, 0.5], "image_std": [0.25, 0.25, 0.25]}))
    d = _descriptor(model=str(tmp_path / "ckpt"))
    assert (d.encoder.mean, d.encoder.std) == ((0.5,) * 3, (0.25,) * 3)
    default = _descriptor(model=str(tiny_clip))
    assert default.encoder.mean == pytest.approx((0.48145466, 0.4578275, 0.40821073))


@pytest.mark.parametrize("kind, message", [
    ("absent", "CLIP directory .*absent does not exist"),
    ("empty directory", "holds no CLIP checkpoint"),
    ("file", "is a file, not a checkpoint directory"),
])
def test_a_bad_directory_is_one_line_saying_how_to_provide_weights(clip_plugins, tmp_path,
                                                                   kind, message):
    path = {"absent": tmp_path / "absent", "empty directory": tmp_path,
            "file": tmp_path / "weights.bin"}[kind]
    if kind == "file":
        path.write_bytes(b"")
    with pytest.raises(ConfigError, match=message) as err:
        _descriptor(model=str(path))
    text = str(err.value)
    assert "\n" not in text
    assert "hf download openai/clip-vit-base-patch32" in text
    assert "--descriptor efficientnet-lite0" in text


@pytest.mark.parametrize("options, message", [
    ({"frames": 0}, "'descriptor.frames' must be at least 1, got 0"),
    ({"threads": -1}, "'descriptor.threads' must be at least 0, got -1"),
])
def test_bad_options_are_config_errors(clip_plugins, tiny_clip, options, message):
    with pytest.raises(ConfigError, match=message):
        _descriptor(model=str(tiny_clip), **options)


def test_missing_weights_stop_the_run_before_it_starts_with_one_line(tmp_path, run_game):
    empty_cache = tmp_path / "hf-cache"
    out = tmp_path / "run"
    result = run_game(*RUN, "--out", out, env={"HF_HUB_CACHE": str(empty_cache)})
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    line = lines[0]
    assert line.startswith("Error: descriptor 'clip': CLIP weights "
                           "'openai/clip-vit-base-patch32' are neither a local directory nor "
                           f"in the Hugging Face cache ({empty_cache})")
    for hint in ("hf download openai/clip-vit-base-patch32 --local-dir DIR", "save_pretrained",
                 "copy DIR here", "--set descriptor.model=DIR", "GAME_CLIP_MODEL=DIR",
                 "--descriptor efficientnet-lite0"):
        assert hint in line
    assert not out.exists()
    assert result.stdout == ""


def test_download_without_network_access_is_the_same_kind_of_line(tmp_path, run_game):
    result = run_game(*RUN, "--set", "descriptor.download=true", "--set",
                      "descriptor.model=game-tests/no-such-clip", "--out", tmp_path / "run",
                      env={"HF_HUB_CACHE": str(tmp_path / "cache"), "HF_HUB_OFFLINE": "1"})
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("Error: descriptor 'clip': could not download CLIP weights "
                           "'game-tests/no-such-clip' (")
    assert "hf download game-tests/no-such-clip --local-dir DIR" in line
    assert not (tmp_path / "run").exists()


def _fake_hub_cache(cache, repo_id, checkpoint):
    """The Hugging Face cache layout of ``repo_id`` holding ``checkpoint``'s files."""
    commit = "0123456789abcdef0123456789abcdef01234567"
    repo = cache / f"models--{repo_id.replace('/', '--')}"
    (repo / "refs").mkdir(parents=True)
    (repo / "refs" / "main").write_text(commit)
    shutil.copytree(checkpoint, repo / "snapshots" / commit)
    return repo / "snapshots" / commit


def test_a_hub_id_is_loaded_from_the_hugging_face_cache_without_network(tmp_path, tiny_clip,
                                                                        tiny_vision, run_game):
    cache = tmp_path / "hf-cache"
    _fake_hub_cache(cache, "game-tests/tiny-clip", tiny_clip)
    out = tmp_path / "run"
    # HF_HUB_OFFLINE is not set: the loader itself must not wait on the network
    result = run_game(*RUN, "--set", "descriptor.model=game-tests/tiny-clip",
                      "--set", "descriptor.frames=2", *TINY_BUDGET, "--out", out,
                      env={"HF_HUB_CACHE": str(cache)})
    assert result.returncode == 0, result.stderr
    import torch
    from game_clip.runtime import AUTO_CPU_LINE

    # no load report, no progress bars: at most descriptor.device=auto's one line
    assert result.stderr == ("" if torch.cuda.is_available() else AUTO_CPU_LINE + "\n")
    from game.store import RunStore

    store = RunStore.open(out)
    try:
        assert store.meta("config")["descriptor"]["model"] == "game-tests/tiny-clip"
        elites = store.elites(1)
    finally:
        store.close()
    assert elites and all(e.behaviour.shape == (2 * tiny_vision["projection_dim"],) for e in elites)


def test_the_plugin_sets_a_passive_omp_wait_policy_unless_one_is_set():
    code = "import os, game_clip, sys; print(os.environ['OMP_WAIT_POLICY'], 'torch' in sys.modules)"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["PASSIVE", "False"]  # and torch is not imported by loading the plugin
    env["OMP_WAIT_POLICY"] = "ACTIVE"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["ACTIVE", "False"]
