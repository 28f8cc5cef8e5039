"""ONNX export of the trained networks, golden input/output pairs for the Rust parity test,
and the manifest that the planner checks before it loads a model."""

import hashlib
import json
import os

import numpy as np
import torch
from torch import nn

from .batches import flat_inputs
from .data import Target
from .tasks import Task

OPSET = 17


class EncoderGraph(nn.Module):
    """One cloud → first-level centres and features and the global feature."""

    def __init__(self, encoder):
        super().__init__()
        self.encoder = encoder

    def forward(self, points, ctr1, idx1, ctr2, idx2):
        c1, f1, glob = self.encoder(points, ctr1, idx1, ctr2, idx2)
        return c1[0], f1[0], glob[0]


class HeadGraph(nn.Module):
    """One encoded cloud and M grasps → M probabilities."""

    def __init__(self, head):
        super().__init__()
        self.head = head

    def forward(self, c1, f1, glob, grasps):
        logits = self.head(c1[None], f1[None], glob[None], grasps[None])
        return torch.sigmoid(logits[0])


class DecoderGraph(nn.Module):
    """The global feature of the target and M latents → M quaternions (w,x,y,z), translations."""

    def __init__(self, decoder):
        super().__init__()
        self.decoder = decoder

    def forward(self, glob, z):
        m = z.shape[0]
        return self.decoder(glob[None].expand(m, -1), z)


class MergedGraph(nn.Module):
    """The paper's form: the object's points and M grasps → M probabilities."""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, points, grasps):
        return torch.sigmoid(self.net(points[None], grasps[None])[0])


def sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _spec(name: str, value: torch.Tensor, dynamic: dict) -> dict:
    shape = [dynamic.get(i, d) for i, d in enumerate(value.shape)]
    return {"name": name, "shape": shape, "dtype": str(value.dtype).removeprefix("torch.")}


def export_graph(module, inputs: dict, outputs: list[str], dynamic: dict, out_dir: str, stem: str) -> dict:
    """Writes `stem`.onnx and its golden pair (golden/`stem`/*.npy); returns its manifest entry."""
    module.eval()
    args = tuple(inputs.values())
    path = os.path.join(out_dir, f"{stem}.onnx")
    tmp = path + ".part"
    axes = {k: {i: "m" for i in v} for k, v in dynamic.items()}
    with torch.no_grad():
        torch.onnx.export(
            module, args, tmp, input_names=list(inputs), output_names=outputs,
            dynamic_axes=axes, opset_version=OPSET, dynamo=False,
            # The weights keep their names (tract folds the transposes when it loads the
            # graph), so that `clutch_train.reexport` reads them back by name.
            do_constant_folding=False,
        )
        results = module(*args)
    if isinstance(results, torch.Tensor):
        results = (results,)
    os.replace(tmp, path)
    gold = os.path.join(out_dir, "golden", stem)
    os.makedirs(gold, exist_ok=True)
    for k, v in list(inputs.items()) + list(zip(outputs, results)):
        a = v.numpy()
        np.save(os.path.join(gold, f"{k}.npy"), a.astype(np.int32) if a.dtype == np.int64 else a)
    dyn = lambda k: {i: "m" for i in dynamic.get(k, [])}
    return {
        "file": f"{stem}.onnx",
        "sha256": sha256(path),
        "inputs": [_spec(k, v, dyn(k)) for k, v in inputs.items()],
        "outputs": [_spec(k, v, dyn(k)) for k, v in zip(outputs, results)],
    }


def export_task(task: Task, model, sample: Target, config: dict, out_dir: str) -> dict:
    """Every graph of `task` with golden pairs computed on `sample`."""
    rng = np.random.default_rng(config["seed"] + 2)
    m = 8
    pick = rng.choice(len(sample.grasps), m)
    grasps = torch.from_numpy(sample.grasps[pick])
    if task.kind == "merged":
        pts = torch.from_numpy(task.points(sample)[: config["merged"]["object_points"]].copy())
        g = export_graph(MergedGraph(model), {"points": pts, "grasps": grasps}, ["probability"],
                         {"grasps": [0], "probability": [0]}, out_dir, task.name)
        return {"merged": g}
    f = flat_inputs(task, [sample])
    enc_in = {k: f[k] for k in ("points", "ctr1", "idx1", "ctr2", "idx2")}
    enc = EncoderGraph(model.encoder)
    files = {"encoder": export_graph(enc, enc_in, ["centres", "features", "global"], {}, out_dir, f"{task.name}_encoder")}
    with torch.no_grad():
        c1, f1, glob = enc(*enc_in.values())
    if task.kind == "vae":
        z = torch.from_numpy(rng.standard_normal((m, model.latent)).astype(np.float32))
        files["decoder"] = export_graph(
            DecoderGraph(model.decoder), {"global": glob, "z": z}, ["quaternion", "translation"],
            {"z": [0], "quaternion": [0], "translation": [0]}, out_dir, f"{task.name}_decoder")
    else:
        files["head"] = export_graph(
            HeadGraph(model.head), {"centres": c1, "features": f1, "global": glob, "grasps": grasps},
            ["probability"], {"grasps": [0], "probability": [0]}, out_dir, f"{task.name}_head")
    return files


def write_grouping_golden(sample_raw: dict, config: dict, out_dir: str, group_fn, centre_fn):
    """Raw clouds of one target with their centring and grouping, for the Rust mirror's test."""
    gold = os.path.join(out_dir, "golden", "grouping")
    os.makedirs(gold, exist_ok=True)
    obj, scene = sample_raw["object"], sample_raw["scene"]
    c = centre_fn(obj)
    np.save(os.path.join(gold, "object_points.npy"), obj)
    np.save(os.path.join(gold, "scene_points.npy"), scene)
    np.save(os.path.join(gold, "centre.npy"), c)
    for cloud, pts in (("object", obj - c), ("scene", scene - c)):
        for k, v in group_fn(pts, config["groups"][cloud]).items():
            np.save(os.path.join(gold, f"{cloud}_{k}.npy"), v.astype(np.int32))


def write_manifest(out_dir: str, manifest: dict):
    path = os.path.join(out_dir, "manifest.json")
    tmp = path + ".part"
    with open(tmp, "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)
