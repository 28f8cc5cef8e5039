"""python -m clutch_train.reexport --models DIR

Writes the encoders and grasp heads of a model folder again in the graph forms that nets.py
exports now, with the same trained weights: for when the graph code changes (a faster form of
the same arithmetic) and the weights do not. Each graph's weights are read out of its ONNX
file, loaded into a module of the manifest's configuration, checked against the old graph
(onnx's reference evaluator, on the golden inputs and on inputs scattered around them) and
exported with export.export_graph; the manifest's graph entries are updated and nothing else
in it. Nothing is written unless every graph agrees with its old one."""

import argparse
import json
import os
import sys

import numpy as np
import onnx
import torch
from onnx import numpy_helper
from onnx.reference import ReferenceEvaluator

from . import export, nets

# The largest difference allowed between an old graph's outputs and the new one's.
TOLERANCE = 1e-4
HEAD_INPUTS = ("centres", "features", "global", "grasps")
ENCODER_INPUTS = ("points", "ctr1", "idx1", "ctr2", "idx2")
ENCODER_OUTPUTS = ["centres", "features", "global"]


class ReexportError(Exception):
    """A graph whose weights cannot be read back or whose new form disagrees with the old."""


def module_weights(graph: onnx.GraphProto, module: torch.nn.Module, prefix: str) -> dict:
    """`module`'s state dict from an exported graph, each tensor by its name (`prefix` +
    name): the exporter keeps the names (export.export_graph, no constant folding)."""
    named = {i.name: numpy_helper.to_array(i) for i in graph.initializer}
    state = {}
    for name in module.state_dict():
        key = prefix + name
        if key not in named:
            raise ReexportError(f"{key} is not in the graph (exported before the weights kept their names?)")
        state[name] = torch.from_numpy(named[key].copy())
    return state


def scattered_grasps(grasps: np.ndarray, n: int, rng) -> np.ndarray:
    """`n` grasps moved up to 3 cm and turned up to 0.3 rad from the golden ones."""
    out = np.repeat(grasps, -(-n // len(grasps)), axis=0)[:n].copy()
    for g in out:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(-0.3, 0.3)
        kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        turn = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
        g[:3, :3] = g[:3, :3] @ turn
        g[:3, 3] += rng.uniform(-0.03, 0.03, size=3)
    return out.astype(np.float32)


def golden(models: str, stem: str, names) -> dict:
    """The golden inputs of graph `stem` (indices as the graphs read them, int64)."""
    out = {}
    for k in names:
        a = np.load(os.path.join(models, "golden", stem, f"{k}.npy"))
        out[k] = a.astype(np.int64) if a.dtype == np.int32 else a
    return out


def agree(name: str, old: onnx.ModelProto, graph: torch.nn.Module, feeds: list, names) -> None:
    """Raises unless `graph` gives `old`'s outputs on every feed within TOLERANCE."""
    reference = ReferenceEvaluator(old)
    for feed in feeds:
        want = reference.run(None, feed)
        with torch.no_grad():
            got = graph(*(torch.from_numpy(feed[k]) for k in names))
        got = (got,) if isinstance(got, torch.Tensor) else got
        worst = max(float(np.abs(w - g.numpy()).max()) for w, g in zip(want, got))
        if not worst <= TOLERANCE:
            raise ReexportError(f"{name}: the new graph differs from the old by {worst:.2e} (> {TOLERANCE:.0e})")


def checked(models: str, name: str, role: str, entry: dict, model: dict, config: dict):
    """Graph `role` of network `name` in the new form, with what export_graph needs."""
    stem = entry["file"].removesuffix(".onnx")
    old = onnx.load(os.path.join(models, entry["file"]))
    rng = np.random.default_rng(config["seed"])
    if role == "head":
        inputs = golden(models, stem, HEAD_INPUTS)
        c1, glob = inputs["features"].shape[1], inputs["global"].shape[0]
        head = nets.GraspHead(config["head"], c1, glob, config["head"]["sigma"])
        head.load_state_dict(module_weights(old.graph, head, "head."))
        graph = export.HeadGraph(head).eval()
        feeds = [inputs, dict(inputs, grasps=scattered_grasps(inputs["grasps"], 256, rng))]
        agree(name, old, graph, feeds, HEAD_INPUTS)
        return graph, inputs, ["probability"], {"grasps": [0], "probability": [0]}, stem
    inputs = golden(models, stem, ENCODER_INPUTS)
    spec = dict(config["encoder"]) | dict(config["groups"][model["cloud"]])
    encoder = nets.Encoder(spec, inputs["points"].shape[1])
    encoder.load_state_dict(module_weights(old.graph, encoder, "encoder."))
    graph = export.EncoderGraph(encoder).eval()
    noisy = inputs["points"].copy()
    noisy[:, :3] += rng.normal(scale=0.005, size=noisy[:, :3].shape).astype(np.float32)
    agree(name, old, graph, [inputs, dict(inputs, points=noisy)], ENCODER_INPUTS)
    return graph, inputs, ENCODER_OUTPUTS, {}, stem


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m clutch_train.reexport", description=__doc__)
    ap.add_argument("--models", required=True, help="model folder with manifest.json (e.g. models)")
    args = ap.parse_args(argv)
    path = os.path.join(args.models, "manifest.json")
    try:
        with open(path) as f:
            manifest = json.load(f)
    except (OSError, ValueError) as e:
        print(f"error: cannot read {path}: {e}", file=sys.stderr)
        return 2
    graphs = [
        (name, role, entry, model)
        for name, model in manifest["models"].items()
        for role, entry in model["files"].items()
        if role in ("head", "encoder")
    ]
    try:
        # Every graph is checked before any file is replaced.
        new = [(name, role, checked(args.models, name, role, entry, model, manifest["config"]))
               for name, role, entry, model in graphs]
    except ReexportError as e:
        print(f"error: {e}; nothing replaced", file=sys.stderr)
        return 1
    for name, role, (graph, inputs, outputs, dynamic, stem) in new:
        feed = {k: torch.from_numpy(v) for k, v in inputs.items()}
        manifest["models"][name]["files"][role] = export.export_graph(graph, feed, outputs, dynamic, args.models, stem)
        print(f"{name} {role}: agrees with its old graph within {TOLERANCE:.0e}; written", flush=True)
    export.write_manifest(args.models, manifest)
    print(f"wrote {path}: {len(new)} graphs in the current forms", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
