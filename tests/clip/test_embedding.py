"""Frames to behaviours, for every descriptor game-clip registers: batching, normalisation,
preprocessing, and the real ImageNet weights of the offline VEM."""

import numpy as np
import pytest
from game.config import build, resolve

DESCRIPTORS = ["clip", "efficientnet-lite0"]


@pytest.fixture(params=DESCRIPTORS)
def descriptor(request, clip_plugins, tiny_clip):
    """Each registered descriptor, 2 frames, built through the config as a run builds it."""
    options = {"frames": 2}
    if request.param == "clip":
        options["model"] = str(tiny_clip)
    config = resolve("blotto", overrides={"components": {"descriptor": request.param},
                                          "descriptor": options})
    return build(config).descriptor


def _frames(batch, n_frames, h=40, w=48, seed=0):
    """Distinct random frames, non-square, so a mixed-up frame or a bad resize shows."""
    return np.random.default_rng(seed).integers(0, 256, (batch, n_frames, h, w, 3), np.uint8)


def _one_frame_alone(descriptor, frame):
    """A single frame through the bare model, normalised: the per-frame reference."""
    import torch
    from game_clip.embedding import preprocess

    with torch.inference_mode():
        e = descriptor.encoder.forward(preprocess(frame[None], descriptor.encoder))[0]
    e = e.numpy().astype(np.float64)
    return e / np.linalg.norm(e)


def test_batched_behaviours_equal_per_frame_embeddings(descriptor):
    frames = _frames(3, descriptor.n_frames)
    b = descriptor.describe([None] * 3, frames)
    d = descriptor.encoder.dim
    assert b.shape == (3, descriptor.dim) and b.dtype == np.float32
    for i in range(3):
        for j in range(descriptor.n_frames):
            np.testing.assert_allclose(b[i, j * d:(j + 1) * d],
                                       _one_frame_alone(descriptor, frames[i, j]), atol=2e-5)


def test_behaviours_do_not_depend_on_how_frames_are_chunked(descriptor):
    frames = _frames(3, descriptor.n_frames, seed=1)
    whole = descriptor.describe([None] * 3, frames)
    descriptor.batch = 4  # 6 frames in 2 passes, the last one short
    np.testing.assert_allclose(descriptor.describe([None] * 3, frames), whole, atol=2e-5)
    parts = np.concatenate([descriptor.describe([None], frames[:1]),
                            descriptor.describe([None] * 2, frames[1:])])
    np.testing.assert_allclose(parts, whole, atol=2e-5)


def test_each_frame_embedding_is_unit_norm(descriptor):
    b = descriptor.describe([None] * 3, _frames(3, descriptor.n_frames, seed=2))
    per_frame = b.reshape(3, descriptor.n_frames, descriptor.encoder.dim)
    np.testing.assert_allclose(np.linalg.norm(per_frame, axis=-1), 1.0, atol=1e-5)
    assert np.abs(b).max() <= 1.0
    # different duels, different behaviours
    assert np.abs(b[0] - b[1]).max() > 1e-3


def test_an_empty_batch_gives_no_behaviours(descriptor):
    out = descriptor.describe([], np.zeros((0, descriptor.n_frames, 8, 8, 3), np.uint8))
    assert out.shape == (0, descriptor.dim) and out.dtype == np.float32


@pytest.mark.parametrize("frames, message", [
    (None, "needs frames"),
    (np.zeros((2, 3, 8, 8, 3), np.uint8), r"expected frames of shape \(2, 2, H, W, 3\)"),
    (np.zeros((2, 2, 8, 8, 3), np.float32), "expected uint8 frames"),
])
def test_frames_of_the_wrong_shape_or_type_are_refused(descriptor, frames, message):
    with pytest.raises(ValueError, match=message):
        descriptor.describe([None, None], frames)


def test_preprocessing_normalises_per_channel_and_resizes_without_a_crop(descriptor):
    from game_clip.embedding import preprocess

    enc = descriptor.encoder
    s = enc.image_size
    rng = np.random.default_rng(3)
    at_size = rng.integers(0, 256, (2, s, s, 3), np.uint8)
    x = preprocess(at_size, enc).numpy()
    expected = (at_size / 255.0 - np.array(enc.mean)) / np.array(enc.std)
    np.testing.assert_allclose(x, expected.transpose(0, 3, 1, 2), atol=1e-5)
    # a wide frame, left half red, right half blue: squashed to s x s, both halves kept
    wide = np.zeros((1, 20, 80, 3), np.uint8)
    wide[:, :, :40, 0] = 255
    wide[:, :, 40:, 2] = 255
    y = preprocess(wide, enc).numpy()[0]
    red = (1.0 - enc.mean[0]) / enc.std[0]
    blue = (1.0 - enc.mean[2]) / enc.std[2]
    assert y.shape == (3, s, s)
    np.testing.assert_allclose(y[0, :, 0], red, atol=1e-5)
    np.testing.assert_allclose(y[2, :, -1], blue, atol=1e-5)


def test_thread_count_is_set_as_asked(clip_plugins, tiny_clip, torch_threads):
    import torch
    from game_clip.runtime import usable_cores

    for threads, expected in ((1, 1), (0, usable_cores())):
        build(resolve("blotto", overrides={"components": {"descriptor": "clip"}, "descriptor": {
            "model": str(tiny_clip), "threads": threads}}))
        assert torch.get_num_threads() == expected


def test_clip_dimension_is_frames_times_the_projection(clip_plugins, tiny_clip, tiny_vision):
    for frames in (1, 5):
        d = build(resolve("blotto", overrides={"components": {"descriptor": "clip"},
                                               "descriptor": {"model": str(tiny_clip),
                                                              "frames": frames}})).descriptor
        assert d.dim == frames * tiny_vision["projection_dim"]


def test_efficientnet_lite0_has_real_imagenet_weights(clip_plugins):
    """A photo of a temple is a building to it, a flower a daisy: random weights would not."""
    import torch
    from game_clip.embedding import preprocess
    from sklearn.datasets import load_sample_image

    d = build(resolve("blotto", overrides={"components": {"descriptor": "efficientnet-lite0"}}))
    enc = d.descriptor.encoder
    assert d.descriptor.dim == 5 * 1280
    photos = np.stack([load_sample_image("china.jpg"), load_sample_image("flower.jpg")])
    with torch.inference_mode():
        pixels = preprocess(photos, enc)
        pooled = enc.forward(pixels)
        logits = enc.model(pixels)
        # the pooled features are exactly what the classifier reads
        torch.testing.assert_close(enc.model._fc(pooled), logits, atol=1e-4, rtol=1e-4)
    top5 = logits.topk(5).indices.tolist()
    buildings = {442, 483, 497, 538, 663, 698, 832}  # bell cote, castle, church, dome, ...
    assert buildings & set(top5[0]), top5[0]
    assert top5[1][0] == 985, top5[1]  # daisy
