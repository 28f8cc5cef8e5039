"""Training loops: seeded, resumable from checkpoints, with progress output."""

import hashlib
import json
import os
import time

import numpy as np
import torch
import torch.nn.functional as F

from . import nets
from .batches import batch, usable
from .data import Target
from .tasks import Task


def build(task: Task, config: dict) -> torch.nn.Module:
    """The untrained network of `task` under `config`."""
    enc = dict(config["encoder"]) | dict(config["groups"][task.cloud])
    if task.kind == "vae":
        return nets.Vae(dict(config["vae"]) | {"encoder": enc}, task.features())
    if task.kind == "merged":
        return nets.MergedCloudEvaluator(config["merged"])
    return nets.Scorer({"encoder": enc, "head": config["head"]}, task.features())


def config_hash(task: Task, config: dict, mined: str | None = None) -> str:
    """What a checkpoint depends on: the parts of the configuration its network reads, and
    for a network that learns them, the mined grasps (`mined`: the sha256 of the mined rounds' records)."""
    parts = ["seed", "train"] + {"vae": ["encoder", "vae"], "scorer": ["encoder", "head"], "merged": ["merged"]}[task.kind]
    used = {k: config[k] for k in parts} | {"groups": config["groups"][task.cloud], "steps": config["steps"][task.name]}
    if task.learns_mined() and mined:
        used["mined"] = mined
        if task.mined_share(config) > 0:
            used["mined_share"] = task.mined_share(config)
    key = json.dumps({"task": task.name, "config": used}, sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def merged_points(task: Task, targets: list[Target], config: dict) -> torch.Tensor:
    n = config["merged"]["object_points"]
    return torch.from_numpy(np.stack([task.points(t)[:n] for t in targets]))


def vae_loss(model, b, kl_weight):
    q, t, mu, logvar = model(b["points"], b["ctr1"], b["idx1"], b["ctr2"], b["idx2"], b["grasps"])
    pred = torch.eye(4).repeat(*q.shape[:-1], 1, 1)
    pred[..., :3, :3] = nets.quat_to_matrix(q)
    pred[..., :3, 3] = t
    cp = nets.control_points(pred)
    truth = nets.control_points(b["grasps"])
    d = (cp - truth).abs().sum(-1).mean(-1)
    d_sym = (cp - truth[..., nets.SYMMETRIC, :]).abs().sum(-1).mean(-1)
    recon = torch.minimum(d, d_sym).mean()
    kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(-1)).mean()
    return recon + kl_weight * kl, recon


def forward_scores(task, model, b, targets, config):
    if task.kind == "merged":
        return model(merged_points(task, targets, config), b["grasps"])
    return model(b["points"], b["ctr1"], b["idx1"], b["ctr2"], b["idx2"], b["grasps"])


def train(task: Task, train_set: list[Target], config: dict, ckpt_dir: str, mined: str | None = None, log=print):
    """Trains `task` for its configured steps, resuming from `ckpt_dir` when a checkpoint of
    the same configuration (and, for a network that learns them, the same mined grasps:
    `mined` is the sha256 of the mined rounds' records) is there. Returns the trained model and the seconds
    spent."""
    seed = config["seed"]
    torch.manual_seed(seed)
    model = build(task, config)
    opt = torch.optim.Adam(model.parameters(), lr=config["train"]["lr"])
    steps = config["steps"][task.name]
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=steps, eta_min=config["train"]["lr"] * 0.05)
    rng = np.random.default_rng(seed)
    step, spent = 0, 0.0
    path = os.path.join(ckpt_dir, f"{task.name}.pt")
    digest = config_hash(task, config, mined)
    if os.path.exists(path):
        ck = torch.load(path, weights_only=False)
        if ck["hash"] == digest:
            model.load_state_dict(ck["model"])
            opt.load_state_dict(ck["opt"])
            sched.load_state_dict(ck["sched"])
            rng.bit_generator.state = ck["rng"]
            torch.set_rng_state(ck["torch_rng"])
            step, spent = ck["step"], ck["seconds"]
            log(f"{task.name}: resumed at step {step}/{steps}")
        else:
            log(f"{task.name}: checkpoint of another configuration ignored")
    pool = usable(task, train_set)
    if not pool:
        raise RuntimeError(f"{task.name}: no training target has examples")
    tc = dict(config["train"])
    if task.kind == "merged":
        tc |= {k: config["merged"][k] for k in ("clouds", "grasps")}
    started = time.time() - spent
    running = None
    model.train()
    while step < steps:
        pick = [pool[i] for i in rng.integers(0, len(pool), tc["clouds"])]
        b = batch(task, pick, tc["grasps"], rng, mined_share=task.mined_share(config))
        if task.kind == "vae":
            loss, metric = vae_loss(model, b, config["vae"]["kl_weight"])
        else:
            logits = forward_scores(task, model, b, pick, config)
            loss = F.binary_cross_entropy_with_logits(logits, b["labels"])
            metric = ((logits > 0) == (b["labels"] > 0.5)).float().mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        step += 1
        running = metric.item() if running is None else 0.95 * running + 0.05 * metric.item()
        if step % tc["log_every"] == 0 or step == steps:
            el = time.time() - started
            what = "reconstruction (m)" if task.kind == "vae" else "accuracy"
            log(f"{task.name}: step {step}/{steps}  loss {loss.item():.4f}  {what} {running:.3f}  {el:.0f} s, {el / step * (steps - step):.0f} s left")
        if step % tc["checkpoint_every"] == 0 or step == steps:
            tmp = path + ".part"
            torch.save(
                {
                    "hash": digest,
                    "model": model.state_dict(),
                    "opt": opt.state_dict(),
                    "sched": sched.state_dict(),
                    "rng": rng.bit_generator.state,
                    "torch_rng": torch.get_rng_state(),
                    "step": step,
                    "seconds": time.time() - started,
                },
                tmp,
            )
            os.replace(tmp, path)
    model.eval()
    return model, time.time() - started
