#!/usr/bin/python3
"""Checks the parts of the baseline examples that a falling loss cannot: the layout slicing
(examples/training.py) against the demo's layout JSON and h5py reads, and PFNN's phase
function (examples/train_pfnn.py) against the Catmull-Rom spline's known values.

Usage: test_baselines.py DATASET_DIR   (an mcst-layout build, e.g. the demo; builds nothing)
Exits non-zero with a message on the first failure. Needs python3-torch, -h5py, -numpy.
"""
import json
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
import training  # noqa: E402  (exits 1 with a message when PyTorch is missing)
from train_mlp import MLP  # noqa: E402
from train_pfnn import PFNN, PhaseLinear, catmull_rom  # noqa: E402
from training import TRAJECTORY, LayoutBlocks  # noqa: E402

import torch  # noqa: E402


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def refused(call):
    try:
        call()
    except SystemExit as e:
        return str(e)
    return None


def check_slicing(root):
    manifest = json.load(open(os.path.join(root, "manifest.json")))
    path = os.path.join(root, next(s["name"] for s in manifest["shards"] if s["split"] == "train"))
    with h5py.File(path, "r") as f:
        layout = json.loads(f.attrs["layout"])
        x = f["X"][:8]
    blocks = LayoutBlocks(layout, "x")
    by_name = {b["name"]: b for b in layout["x"]}
    k, j, c = by_name["fine_past"]["shape"]
    xt = torch.from_numpy(x)
    fine = x[:, by_name["fine_past"]["start"]:by_name["fine_past"]["stop"]].reshape(8, k, j, c)
    check(np.array_equal(blocks.past(xt, "fine_past", 1).numpy(), fine[:, 0].reshape(8, -1)),
          "past(fine_past, 1) is not past frame 0 (i-1) of the block")
    check(np.array_equal(blocks.past(xt, "fine_past", k).numpy(), fine.reshape(8, -1)),
          "past(fine_past, K) is not the whole block")
    want = np.concatenate([x[:, by_name[n]["start"]:by_name[n]["stop"]] for n in TRAJECTORY], axis=1)
    check(np.array_equal(blocks.take(xt, TRAJECTORY).numpy(), want), "take(TRAJECTORY) is not the blocks side by side")
    seq = xt.view(2, 4, -1)
    check(torch.equal(blocks.take(seq, TRAJECTORY), blocks.take(xt, TRAJECTORY).view(2, 4, -1)),
          "take() on [B, T, D] differs from take() on [B*T, D]")
    check(refused(lambda: blocks.require("no_such_block")) is not None, "a missing block was accepted")
    message = refused(lambda: blocks.require("fine_past", layout="pfnn", script="x.py"))
    check(message is not None and "pfnn" in message and "mcst" in message, f"a wrong layout was accepted: {message}")
    check(refused(lambda: blocks.past(xt, "fine_past", k + 1)) is not None, "more past frames than K were accepted")
    trajectory = sum(by_name[n]["stop"] - by_name[n]["start"] for n in TRAJECTORY)
    for past, width in ((1, j * 6 + trajectory), (k, k * j * 6 + trajectory)):
        model = MLP(blocks, past, 3, 8)
        check(model.input_width == width and model.net[0].in_features == width,
              f"MLP with {past} past frames: {model.input_width} inputs, expected {width}")
        check(torch.equal(model.inputs(xt)[:, :past * j * 6], torch.from_numpy(fine[:, :past].reshape(8, -1))),
              f"MLP with {past} past frames: the first inputs are not the past poses")
    print(f"slicing: fine_past [{k}, {j}, {c}], trajectory {trajectory} columns, MLP widths as the layout says")


def check_phase_function():
    t = torch.tensor([0.0, 0.25, 0.5, 0.75])
    check(torch.allclose(catmull_rom(t), torch.eye(4), atol=1e-7), "at phase k/4 the weights are not control point k")
    phases = torch.linspace(0, 0.999, 400)
    w = catmull_rom(phases)
    check(torch.allclose(w.sum(1), torch.ones(400), atol=1e-6), "the Catmull-Rom weights do not sum to 1")
    # Halfway between points k and k+1 the cubic gives -1/16, 9/16, 9/16, -1/16 to k-1 .. k+2.
    half = catmull_rom(torch.tensor([0.125]))[0]
    check(torch.allclose(half, torch.tensor([9 / 16, 9 / 16, -1 / 16, -1 / 16]), atol=1e-6),
          f"phase 1/8 gives {half.tolist()}")
    # Continuous around the cycle: just below 1 is next to 0.
    check(torch.allclose(catmull_rom(torch.tensor([1 - 1e-6])), catmull_rom(torch.tensor([0.0])), atol=1e-4),
          "the weights jump at phase 1 -> 0")
    # A phase-functioned layer at phase k/4 is the plain linear layer of control set k.
    torch.manual_seed(0)
    layer = PhaseLinear(5, 3)
    x = torch.randn(4, 5)
    out = layer(x, catmull_rom(t))
    for k in range(4):
        check(torch.allclose(out[k], x[k] @ layer.weight[k] + layer.bias[k], atol=1e-5),
              f"the layer at phase {k}/4 is not control set {k}")
    print("phase function: control points at k/4, weights sum to 1, 9/16 halfway, continuous at 1 -> 0")


def check_pfnn_shape():
    layout = {"name": "pfnn", "x": [{"name": n, "start": 2 * i, "stop": 2 * i + 2, "shape": [2]} for i, n in
                                    enumerate(("trajectory_positions", "trajectory_directions", "trajectory_gaits",
                                               "joint_positions", "joint_velocities", "trajectory_heights"))]}
    model = PFNN(LayoutBlocks(layout, "x"), 7, 4)
    y = model(torch.randn(3, 12), torch.tensor([0.1, 0.5, 0.9]))
    check(y.shape == (3, 7) and model.input_width == 12, f"PFNN output {tuple(y.shape)}")


def main(root):
    torch.set_num_threads(1)
    check_slicing(root)
    check_phase_function()
    check_pfnn_shape()
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: test_baselines.py DATASET_DIR", file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(main(sys.argv[1]))
    except Failure as e:
        print(f"test_baselines: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
