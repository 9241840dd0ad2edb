"""Where the VEM runs (issue #16): ``descriptor.device``, ``descriptor.dtype``,
``descriptor.batch``, and one model per process. No GPU is needed: CUDA is faked by patching
``torch.cuda`` and the move of the weights (``Encoder.place``), never by moving tensors."""

import logging
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from game.config import ConfigError, build, resolve

#: as conftest.HF_VARS: no model from the host's environment
HF_VARS = ("GAME_CLIP_MODEL", "HF_HUB_OFFLINE", "HF_HOME", "HF_HUB_CACHE")


def _descriptor(name="clip", **options):
    return build(resolve("blotto", overrides={"components": {"descriptor": name},
                                              "descriptor": options})).descriptor


@pytest.fixture
def runtime(monkeypatch):
    """game_clip.runtime with an empty model cache and the auto line not yet said."""
    from game_clip import runtime

    monkeypatch.setattr(runtime, "_MODELS", {})
    monkeypatch.setattr(runtime, "_said_cpu", False)
    return runtime


@pytest.fixture
def no_cuda(monkeypatch):
    """A CPU-only torch, on any machine."""
    import torch

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    monkeypatch.setattr(torch.version, "cuda", None)
    return torch


@pytest.fixture
def fake_cuda(monkeypatch, runtime):
    """torch sees two CUDA devices (bfloat16-capable); moving weights records, moves nothing."""
    import torch
    from game_clip.embedding import Encoder

    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 2)
    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda: True)
    moves = []

    def place(self, device, dtype):
        moves.append((device, dtype))
        self.device, self.dtype = device, dtype
        return self

    monkeypatch.setattr(Encoder, "place", place)
    return moves


def _frames(batch, n_frames, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (batch, n_frames, 40, 48, 3), np.uint8)


# --- auto, cpu, cuda, cuda:N ------------------------------------------------------------------

def test_auto_without_cuda_runs_on_the_cpu_and_says_so_in_one_line_once_per_process(
        tiny_clip, tmp_path):
    from game_clip.runtime import AUTO_CPU_LINE

    code = (
        "from game.config import build, resolve\n"
        "for name, options in [('clip', {'model': MODEL}), ('clip', {'model': MODEL}),"
        " ('efficientnet-lite0', {})]:\n"
        "    d = build(resolve('blotto', overrides={'components': {'descriptor': name},"
        " 'descriptor': options})).descriptor\n"
        "    print(d.encoder.device, d.encoder.dtype, d.batch)\n"
    ).replace("MODEL", repr(str(tiny_clip)))
    env = {k: v for k, v in os.environ.items() if k not in HF_VARS}
    env["GAME_LOAD_PLUGINS"] = "game-blotto,game-clip"
    env["CUDA_VISIBLE_DEVICES"] = ""  # no CUDA device, on a GPU machine too
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["cpu float32 64", "cpu float32 64",
                                          "cpu float32 32"]
    # three descriptors built, one line on stderr, and only that line
    assert result.stderr == AUTO_CPU_LINE + "\n"
    assert AUTO_CPU_LINE == ("game-clip: torch sees no CUDA device, so the VEM runs on the CPU "
                             "(descriptor.device=auto; --set descriptor.device=cpu chooses it "
                             "without this line)")


def test_an_explicit_cpu_says_nothing(clip_plugins, tiny_clip, runtime, no_cuda, caplog):
    with caplog.at_level(logging.DEBUG, logger="game_clip"):
        d = _descriptor(model=str(tiny_clip), device="cpu")
    assert (d.encoder.device, d.batch) == ("cpu", 64)
    assert caplog.records == []


def test_auto_logs_a_warning_of_the_game_clip_logger_once(runtime, no_cuda, caplog):
    with caplog.at_level(logging.DEBUG, logger="game_clip"):
        assert runtime.resolve_device("auto") == runtime.Placement("cpu", "float32")
        assert runtime.resolve_device("auto") == runtime.Placement("cpu", "float32")
    assert [(r.name, r.levelno, r.getMessage()) for r in caplog.records] == [
        ("game_clip", logging.WARNING, runtime.AUTO_CPU_LINE)]


def test_cuda_without_cuda_is_one_line_naming_the_fix(clip_plugins, tiny_clip, runtime,
                                                      no_cuda):
    for device in ("cuda", "cuda:1"):
        with pytest.raises(ConfigError) as err:
            _descriptor(model=str(tiny_clip), device=device)
        assert str(err.value) == (
            f"descriptor 'clip': descriptor.device={device} but torch {no_cuda.__version__} is "
            "a CPU-only build; use --set descriptor.device=cpu, or install a CUDA build of "
            "torch (pytorch.org's instructions for your CUDA version)")
    assert runtime._MODELS == {}  # refused before any model was loaded


def test_a_cuda_torch_that_sees_no_gpu_says_so(runtime, no_cuda, monkeypatch):
    monkeypatch.setattr(no_cuda.version, "cuda", "12.4")
    with pytest.raises(ValueError, match=r"^descriptor.device=cuda but torch \S+ is built for "
                                         r"CUDA 12.4 but sees no GPU; use --set "
                                         r"descriptor.device=cpu, or install"):
        runtime.resolve_device("cuda")


def test_cuda_without_cuda_stops_game_run_before_anything_is_written(tiny_clip, tmp_path,
                                                                    run_game):
    out = tmp_path / "run"
    result = run_game("run", "--plugin", "blotto", "--descriptor", "clip", "--executor",
                      "serial", "--quiet", "--set", f"descriptor.model={tiny_clip}",
                      "--set", "descriptor.device=cuda", "--out", out,
                      env={"CUDA_VISIBLE_DEVICES": ""})  # no CUDA device, on a GPU too
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("Error: descriptor 'clip': descriptor.device=cuda but torch ")
    assert "use --set descriptor.device=cpu, or install a CUDA build of torch" in line
    assert not out.exists() and result.stdout == ""


def test_auto_picks_cuda_when_torch_sees_it_and_says_nothing(runtime, fake_cuda, caplog):
    with caplog.at_level(logging.DEBUG, logger="game_clip"):
        assert runtime.resolve_device("auto") == runtime.Placement("cuda:0", "float32")
        assert runtime.resolve_device("cuda") == runtime.Placement("cuda:0", "float32")
        assert runtime.resolve_device("cuda:1", "float16") == runtime.Placement("cuda:1",
                                                                                 "float16")
        assert runtime.resolve_device("cpu") == runtime.Placement("cpu", "float32")
    assert caplog.records == []


def test_a_cuda_index_beyond_the_count_is_one_line(clip_plugins, tiny_clip, runtime, fake_cuda):
    with pytest.raises(ConfigError) as err:
        _descriptor(model=str(tiny_clip), device="cuda:2")
    assert str(err.value) == (
        "descriptor 'clip': descriptor.device=cuda:2 but torch sees 2 CUDA devices (cuda:0 to "
        "cuda:1); use one of them, or --set descriptor.device=cpu")
    assert fake_cuda == []


def test_on_cuda_the_model_is_moved_there_and_the_batch_is_256(clip_plugins, tiny_clip,
                                                               runtime, fake_cuda):
    d = _descriptor(model=str(tiny_clip), dtype="float16")
    assert fake_cuda == [("cuda:0", "float16")]
    assert (d.encoder.device, d.encoder.dtype, d.batch) == ("cuda:0", "float16", 256)
    e = _descriptor("efficientnet-lite0", device="cuda:1", dtype="bfloat16", batch=512)
    assert fake_cuda[1:] == [("cuda:1", "bfloat16")]
    assert (e.encoder.device, e.batch) == ("cuda:1", 512)


@pytest.mark.parametrize("device", ["gpu", "cuda:", "CUDA", "cuda:-1", "cpu:0", ""])
def test_a_misspelled_device_is_one_line_listing_the_choices(clip_plugins, tiny_clip, runtime,
                                                             device):
    with pytest.raises(ConfigError) as err:
        _descriptor(model=str(tiny_clip), device=device)
    assert str(err.value) == ("descriptor 'clip': descriptor.device must be auto, cpu, cuda or "
                              f"cuda:N, got {device!r}")


# --- dtype ------------------------------------------------------------------------------------

@pytest.mark.parametrize("device, dtype, why", [
    ("cpu", "float16", "descriptor.device=cpu is the CPU"),
    ("cpu", "bfloat16", "descriptor.device=cpu is the CPU"),
    ("auto", "float16", "descriptor.device=auto found no CUDA device"),
])
def test_half_precision_on_the_cpu_is_refused_in_one_line(clip_plugins, tiny_clip, runtime,
                                                          no_cuda, device, dtype, why):
    with pytest.raises(ConfigError) as err:
        _descriptor("efficientnet-lite0", device=device, dtype=dtype)
    assert str(err.value) == (f"descriptor 'efficientnet-lite0': descriptor.dtype={dtype} "
                              f"needs a CUDA device, and {why}; use --set "
                              "descriptor.dtype=float32 on the CPU")
    assert runtime._MODELS == {}


def test_an_unknown_dtype_is_refused_by_its_option(clip_plugins, tiny_clip):
    with pytest.raises(ConfigError, match="descriptor.dtype.*float32, float16, bfloat16"):
        _descriptor(model=str(tiny_clip), dtype="float64")


def test_bfloat16_on_a_gpu_without_it_is_refused(runtime, fake_cuda, monkeypatch):
    import torch

    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda: False)
    with pytest.raises(ValueError, match=r"^descriptor.dtype=bfloat16 is not supported by "
                                         r"cuda:0; use --set descriptor.dtype=float16$"):
        runtime.resolve_device("auto", "bfloat16")


# --- one model per process --------------------------------------------------------------------

def test_a_model_is_loaded_once_per_model_device_and_dtype(clip_plugins, tiny_clip, tmp_path,
                                                           runtime, monkeypatch):
    import game_clip.clip
    import game_clip.efficientnet

    loads = []
    for module, name in ((game_clip.clip, "load_clip"),
                         (game_clip.efficientnet, "load_efficientnet_lite0")):
        real = getattr(module, name)

        def counted(*args, _real=real, _name=name):
            loads.append(_name)
            return _real(*args)

        monkeypatch.setattr(module, name, counted)
    a = _descriptor(model=str(tiny_clip), frames=1, device="cpu")
    b = _descriptor(model=str(tiny_clip), frames=3, batch=7)  # auto -> cpu: the same model
    assert loads == ["load_clip"]
    assert a.encoder is b.encoder and (a.batch, b.batch, b.dim) == (64, 7, 3 * 16)
    shutil.copytree(tiny_clip, tmp_path / "other")
    c = _descriptor(model=str(tmp_path / "other"))  # another checkpoint: its own load
    assert loads == ["load_clip"] * 2 and c.encoder is not a.encoder
    _descriptor("efficientnet-lite0")
    _descriptor("efficientnet-lite0", frames=2)
    assert loads == ["load_clip"] * 2 + ["load_efficientnet_lite0"]
    assert sorted(runtime._MODELS) == sorted([
        ("clip", str(tiny_clip.resolve()), "cpu", "float32"),
        ("clip", str((tmp_path / "other").resolve()), "cpu", "float32"),
        ("efficientnet-lite0", "wheel", "cpu", "float32")])


def test_another_device_or_dtype_is_another_load(clip_plugins, tiny_clip, runtime, fake_cuda,
                                                 monkeypatch):
    import game_clip.clip

    loads = []
    real = game_clip.clip.load_clip
    monkeypatch.setattr(game_clip.clip, "load_clip",
                        lambda directory: loads.append(1) or real(directory))
    for device, dtype in (("cpu", "float32"), ("cuda:0", "float32"), ("auto", "float32"),
                          ("cuda", "float16"), ("cuda:1", "float16")):
        _descriptor(model=str(tiny_clip), device=device, dtype=dtype)
    assert len(loads) == 4  # auto is cuda:0, float32, loaded already
    assert fake_cuda == [("cpu", "float32"), ("cuda:0", "float32"), ("cuda:0", "float16"),
                         ("cuda:1", "float16")]


# --- batch ------------------------------------------------------------------------------------

def test_behaviours_do_not_depend_on_the_batch(clip_plugins, tiny_clip, monkeypatch):
    frames = _frames(4, 2, seed=5)  # 8 images
    one = _descriptor(model=str(tiny_clip), frames=2, batch=1, device="cpu")
    many = _descriptor(model=str(tiny_clip), frames=2, batch=32, device="cpu")
    ragged = _descriptor(model=str(tiny_clip), frames=2, batch=3, device="cpu")
    encoder = one.encoder
    passes = []
    real = encoder.forward
    monkeypatch.setattr(encoder, "forward", lambda pixels: passes.append(len(pixels))
                        or real(pixels))
    b1 = one.describe([None] * 4, frames)
    assert passes == [1] * 8
    passes.clear()
    b32 = many.describe([None] * 4, frames)
    assert passes == [8]
    passes.clear()
    b3 = ragged.describe([None] * 4, frames)
    assert passes == [3, 3, 2]
    np.testing.assert_allclose(b1, b32, atol=1e-5, rtol=0)
    np.testing.assert_allclose(b3, b32, atol=1e-5, rtol=0)
    assert np.abs(b32[0] - b32[1]).max() > 1e-3  # distinct duels stay distinct


def test_a_negative_batch_is_refused_by_its_option(clip_plugins, tiny_clip):
    with pytest.raises(ConfigError, match="'descriptor.batch' must be at least 0, got -1"):
        _descriptor(model=str(tiny_clip), batch=-1)
