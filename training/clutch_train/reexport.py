"""python -m clutch_train.reexport --models DIR

Writes the grasp heads of a model folder again in the graph form that nets.GraspHead exports
now, with the same trained weights: for when the graph code changes (a faster form of the same
arithmetic) and the weights do not. Each head's weights are read out of its ONNX file, loaded
into a GraspHead of the manifest's configuration, checked against the old graph (onnx's
reference evaluator, on the golden inputs and on grasps scattered around them) and exported
with export.export_graph; the manifest's graph entries are updated and nothing else in it.
Nothing is written unless every head agrees with its old graph."""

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

# The largest difference allowed between the old graph's probabilities and the new one's.
TOLERANCE = 1e-4


class ReexportError(Exception):
    """A head whose weights cannot be read back or whose new graph disagrees with the old."""


def head_weights(graph: onnx.GraphProto, head: nets.GraspHead) -> dict:
    """The head's state dict from an exported graph: parameters exported under their names
    are taken as they are; the linear layers' weights, which the exporter folds into
    transposed MatMul constants, are matched by shape in graph order (each used once)."""
    inits = [(i.name, numpy_helper.to_array(i)) for i in graph.initializer]
    named = dict(inits)
    folded = [(n, a) for n, a in inits if not n.startswith("head.")]
    used = set()

    def take(shape):
        for n, a in folded:
            if n not in used and tuple(a.shape) == tuple(shape):
                used.add(n)
                return torch.from_numpy(a.T.copy())
        raise ReexportError(f"no unused folded weight of shape {tuple(shape)}")

    state = {}
    first = head.per_point[0]
    k = first.in_features - 3
    for name, value in head.state_dict().items():
        key = f"head.{name}"
        if key in named:
            state[name] = torch.from_numpy(named[key].copy())
        elif name == "per_point.0.weight":
            # Split by the exporter: the gathered part and the hand point's own coordinates.
            a = take((k, first.out_features))
            b = take((3, first.out_features))
            state[name] = torch.cat([a, b], dim=1)
        elif name.endswith(".weight"):
            state[name] = take(tuple(reversed(value.shape)))
        else:
            raise ReexportError(f"{key} is not in the graph")
    left = [n for n, _ in folded if n not in used]
    if left:
        raise ReexportError(f"weights of the graph not read: {left}")
    return state


def scattered(grasps: np.ndarray, n: int, seed: int) -> np.ndarray:
    """`n` grasps moved up to 3 cm and turned up to 0.3 rad from the golden ones."""
    rng = np.random.default_rng(seed)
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


def checked_head(models: str, name: str, entry: dict, config: dict):
    """`name`'s head in the new form with its golden inputs, checked against the old graph."""
    stem = entry["file"].removesuffix(".onnx")
    old = onnx.load(os.path.join(models, entry["file"]))
    gold = os.path.join(models, "golden", stem)
    inputs = {k: np.load(os.path.join(gold, f"{k}.npy")) for k in ("centres", "features", "global", "grasps")}
    c1, glob = inputs["features"].shape[1], inputs["global"].shape[0]
    head = nets.GraspHead(config["head"], c1, glob, config["head"]["sigma"])
    head.load_state_dict(head_weights(old.graph, head))
    graph = export.HeadGraph(head).eval()
    reference = ReferenceEvaluator(old)
    many = scattered(inputs["grasps"], 256, config["seed"])
    for grasps in (inputs["grasps"], many):
        feed = dict(inputs, grasps=grasps)
        want = reference.run(None, feed)[0]
        with torch.no_grad():
            got = graph(*(torch.from_numpy(feed[k]) for k in ("centres", "features", "global", "grasps"))).numpy()
        worst = float(np.abs(want - got).max())
        if not worst <= TOLERANCE:
            raise ReexportError(f"{name}: the new graph differs from the old by {worst:.2e} (> {TOLERANCE:.0e})")
    print(f"{name}: {len(many)} grasps agree with the old graph within {TOLERANCE:.0e}", flush=True)
    return graph, {k: torch.from_numpy(v) for k, v in inputs.items()}, stem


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
    heads = [(n, m["files"]["head"]) for n, m in manifest["models"].items() if "head" in m["files"]]
    try:
        # Every head is checked before any file is replaced.
        checked = {name: checked_head(args.models, name, entry, manifest["config"]) for name, entry in heads}
    except ReexportError as e:
        print(f"error: {e}; nothing replaced", file=sys.stderr)
        return 1
    for name, (graph, feed, stem) in checked.items():
        manifest["models"][name]["files"]["head"] = export.export_graph(
            graph, feed, ["probability"], {"grasps": [0], "probability": [0]}, args.models, stem)
    export.write_manifest(args.models, manifest)
    print(f"wrote {path}: {len(checked)} heads in the current graph form", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
