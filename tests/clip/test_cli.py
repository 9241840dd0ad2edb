"""End to end: ``game run`` on the example domain with each VEM, as a user runs it."""

import json

import numpy as np
import pytest
from click.testing import CliRunner
from game.cli import cli
from game.store import RunStore

SMALL = ["--plugin", "blotto", "--quiet", "--set", "n_gen=2", "--set", "n_task=4",
         "--set", "n_cell=3", "--set", "budget=24", "--set", "n_init=6", "--set", "batch_size=8"]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def _elite_behaviours(out):
    store = RunStore.open(out)
    try:
        config = store.meta("config")
        rows = [e for g in (1, 2) for e in store.elites(g)]
    finally:
        store.close()
    return config, np.stack([r.behaviour for r in rows])


def _check_run(out, n_frames, dim):
    shown = json.loads(invoke("show", out, "--json").output)
    assert shown["status"] == "done"
    assert [g["side"] for g in shown["generations"]] == ["blue", "red", "blue"]
    config, behaviours = _elite_behaviours(out)
    assert behaviours.shape[1] == n_frames * dim
    norms = np.linalg.norm(behaviours.reshape(len(behaviours), n_frames, dim), axis=-1)
    np.testing.assert_allclose(norms, 1.0, atol=1e-5)
    return config, behaviours


def test_run_with_a_local_clip_directory(clip_plugins, tiny_clip, tiny_vision, tmp_path):
    out = tmp_path / "run"
    result = invoke("run", *SMALL, "--descriptor", "clip", "--executor", "serial",
                    "--set", f"descriptor.model={tiny_clip}", "--out", out)
    assert result.exit_code == 0, result.output
    config, _ = _check_run(out, 5, tiny_vision["projection_dim"])
    assert config["descriptor"] == {"model": str(tiny_clip), "frames": 5, "threads": 0,
                                    "download": False, "device": "auto", "dtype": "float32",
                                    "batch": 0}


def test_run_with_the_offline_efficientnet_lite0(clip_plugins, tmp_path):
    out = tmp_path / "run"
    # 224 x 224 per frame whatever the renderer's size: keep the run to a few dozen frames
    tiny = ["--set", "n_gen=1", "--set", "n_task=2", "--set", "n_cell=2", "--set", "budget=8",
            "--set", "n_init=2"]
    result = invoke("run", *SMALL, *tiny, "--descriptor", "efficientnet-lite0",
                    "--set", "descriptor.frames=2", "--executor", "serial", "--out", out)
    assert result.exit_code == 0, result.output
    store = RunStore.open(out)
    try:
        behaviours = np.stack([e.behaviour for e in store.elites(1)])
    finally:
        store.close()
    assert behaviours.shape[1] == 2 * 1280
    np.testing.assert_allclose(np.linalg.norm(behaviours.reshape(-1, 1280), axis=-1), 1.0,
                               atol=1e-5)


@pytest.mark.slow
def test_clip_in_the_main_process_beside_worker_processes(clip_plugins, tiny_clip, tiny_vision,
                                                          tmp_path):
    """The default executor: spawned workers render frames, the model embeds them here; the
    result is the serial run's."""
    runs = {}
    for executor in ("serial", "process"):
        out = tmp_path / executor
        result = invoke("run", *SMALL, "--descriptor", "clip", "--executor", executor,
                        "--workers", "2", "--set", f"descriptor.model={tiny_clip}",
                        "--set", "descriptor.frames=2", "--out", out)
        assert result.exit_code == 0, result.output
        runs[executor] = _check_run(out, 2, tiny_vision["projection_dim"])[1]
    np.testing.assert_array_equal(runs["serial"], runs["process"])


def test_same_seed_gives_the_same_behaviours(clip_plugins, tiny_clip, tmp_path):
    runs = []
    for name in ("a", "b"):
        out = tmp_path / name
        result = invoke("run", *SMALL, "--descriptor", "clip", "--executor", "serial",
                        "--seed", "4", "--set", f"descriptor.model={tiny_clip}",
                        "--set", "descriptor.frames=2", "--out", out)
        assert result.exit_code == 0, result.output
        runs.append(_elite_behaviours(out)[1])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_missing_weights_end_in_one_error_line_in_the_cli(clip_plugins, tmp_path):
    result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--descriptor", "clip",
                                      "--set", "descriptor.model=game-tests/not-cached",
                                      "--out", str(tmp_path / "run")])
    assert result.exit_code == 2
    (line,) = result.output.strip().splitlines()
    assert line.startswith("Error: descriptor 'clip': CLIP weights 'game-tests/not-cached' are "
                           "neither a local directory nor in the Hugging Face cache")
    assert not (tmp_path / "run").exists()
