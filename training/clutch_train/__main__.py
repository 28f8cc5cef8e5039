"""python -m clutch_train --data DIR --config FILE --out DIR [--only NAME,...]

Trains the networks on a `clutch dataset` export, validates them on held-out scenes, exports
them to ONNX with golden pairs and writes the manifest. Reruns resume from the checkpoints."""

import argparse
import hashlib
import json
import os
import sys
import time

import numpy as np
import torch

from . import data, export, grouping, nets
from .tasks import TASKS
from .train import train
from .validate import validate


def log(msg: str):
    print(msg, flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m clutch_train", description=__doc__)
    ap.add_argument("--data", required=True, help="folder written by `clutch dataset`")
    ap.add_argument("--config", required=True, help="training configuration (JSON)")
    ap.add_argument("--out", required=True, help="folder for the ONNX files and manifest")
    ap.add_argument("--checkpoints", default=None, help="checkpoint folder (default: OUT/../training/checkpoints)")
    ap.add_argument("--only", default=None, help="comma-separated networks (default: all)")
    ap.add_argument(
        "--rounds", type=int, default=len(data.ROUNDS),
        help=f"learn the grasps of the first N rounds of `clutch mine` only (default: all {len(data.ROUNDS)})",
    )
    args = ap.parse_args(argv)
    with open(args.config) as f:
        config = json.load(f)
    torch.set_num_threads(config["threads"])
    names = args.only.split(",") if args.only else list(TASKS)
    for n in names:
        if n not in TASKS:
            log(f"error: unknown network {n!r}; known: {', '.join(TASKS)}")
            return 2
    manifest_path = os.path.join(args.data, "manifest.json")
    if not os.path.exists(manifest_path):
        log(f"error: {manifest_path} missing: export the data first with `clutch dataset --out {args.data}`")
        return 2
    ckpt = args.checkpoints or os.path.join(os.path.dirname(os.path.abspath(args.out)), "training", "checkpoints")
    os.makedirs(ckpt, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)
    started = time.time()
    log(f"loading {args.data} …")
    rounds = data.mined_rounds(args.data, args.rounds)
    targets = data.load(args.data, config["groups"], rounds, log=log)
    train_set, val_set = data.split(targets)
    log(f"{len(train_set)} training and {len(val_set)} validation targets ({time.time() - started:.0f} s)")
    with open(manifest_path, "rb") as f:
        data_sha = hashlib.sha256(f.read()).hexdigest()
    with open(manifest_path) as f:
        dm = json.load(f)
    mined, mined_sha = [], None
    if rounds:
        digest = hashlib.sha256()
        for record, _ in rounds:
            with open(os.path.join(args.data, record), "rb") as f:
                raw = f.read()
            mined.append(json.loads(raw))
            digest.update(raw)
        mined_sha = digest.hexdigest()
    previous = {}
    out_manifest = os.path.join(args.out, "manifest.json")
    if os.path.exists(out_manifest):
        with open(out_manifest) as f:
            old = json.load(f)
        if old.get("config") == config and old.get("data", {}).get("manifest_sha256") == data_sha:
            previous = old.get("models", {})
    sample = val_set[0] if val_set else train_set[0]
    models = dict(previous)
    for name in names:
        task = TASKS[name]
        model, seconds = train(task, train_set, config, ckpt, mined=mined_sha, log=log)
        metrics = validate(task, model, val_set, config)
        log(f"{name}: validation {json.dumps(metrics)}")
        files = export.export_task(task, model, sample, config, args.out)
        models[name] = {
            "description": task.description,
            "cloud": task.cloud,
            "mask_feature": task.mask,
            "steps": config["steps"][name],
            "train_seconds": round(seconds, 1),
            "validation": metrics,
            "files": files,
        }
    raw = {"object": sample.object_points + sample.centre, "scene": sample.scene_points + sample.centre}
    export.write_grouping_golden(raw, config, args.out, grouping.group, data.centre_of)
    export.write_manifest(
        args.out,
        {
            "format": 1,
            "config_file": os.path.basename(args.config),
            "config": config,
            "data": {
                "folder": os.path.basename(os.path.normpath(args.data)),
                "manifest_sha256": data_sha,
                "seed": dm["seed"],
                "scenes": dm["scenes"],
                "training_targets": len(train_set),
                "validation_targets": len(val_set),
                "validation_split": "every 10th scene",
                "mined": mined or None,
            },
            "frames": "clouds and grasps centred on the mean of the target's points; grasps 4x4, approach +z, fingers along x",
            "gripper_points": nets.gripper_points().tolist(),
            "opset": export.OPSET,
            "torch": torch.__version__,
            "models": models,
        },
    )
    log(f"wrote {out_manifest} ({len(models)} networks) in {time.time() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
