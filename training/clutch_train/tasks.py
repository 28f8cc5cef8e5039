"""What each network learns: its cloud, its point features, which grasps and which label."""

from dataclasses import dataclass

import numpy as np

from .data import MINED, Target


@dataclass(frozen=True)
class Task:
    """One network to train."""

    name: str
    kind: str  # "scorer", "vae" or "merged"
    cloud: str  # "object" or "scene"
    mask: bool  # the target mask as a fourth point feature
    description: str

    def features(self) -> int:
        return 4 if self.mask else 3

    def points(self, t: Target) -> np.ndarray:
        if self.cloud == "object":
            return t.object_points
        if self.mask:
            return np.concatenate([t.scene_points, t.mask[:, None]], axis=1)
        return t.scene_points

    def groups(self, t: Target) -> dict:
        return t.object_groups if self.cloud == "object" else t.scene_groups

    def learns_mined(self) -> bool:
        """Whether the network learns the sampler's mined proposals (category 4) too."""
        return self.name in ("evaluator", "evaluator_merged", "collision_net")

    def mined_share(self, config: dict) -> float:
        """The share of each cloud's training grasps drawn from the mined proposals: `mined.share`
        in the configuration for the cascade's evaluator and CollisionNet; 0 (in proportion to
        their number) for the others, the merged reference form included (its 400 steps learned
        nothing with half of each batch mined: validation accuracy 0.5)."""
        if self.name not in ("evaluator", "collision_net"):
            return 0.0
        return float(config.get("mined", {}).get("share", 0.0))

    def examples(self, t: Target):
        """(indices of the grasps used, their labels) for a scorer; positives for a VAE."""
        if self.kind == "vae":
            idx = np.flatnonzero((t.success == 1) & (t.category == 0))
            return idx, np.ones(len(idx), np.float32)
        if self.name == "collision_net":
            idx = np.concatenate([t.balanced, np.flatnonzero(t.category == MINED)])
            return idx, t.collides[idx]
        if self.learns_mined():
            idx = np.flatnonzero((t.category <= 2) | (t.category == MINED))
            return idx, t.success[idx]
        idx = np.flatnonzero(t.category < MINED)
        return idx, t.success[idx] * (1.0 - t.collides[idx])


TASKS = {
    t.name: t
    for t in [
        Task("sampler", "vae", "object", False, "VAE grasp sampler on the target's points"),
        Task("evaluator", "scorer", "object", False, "grasp evaluator P(S | X_o, g)"),
        Task("collision_net", "scorer", "scene", False, "CollisionNet P(C | X, g)"),
        Task("single_stage", "scorer", "scene", True, "single-stage P(S, ¬C | X, g), target mask as a feature"),
        Task("sampler_agnostic", "vae", "scene", False, "instance-agnostic VAE sampler on the scene crop"),
        Task("single_stage_agnostic", "scorer", "scene", False, "instance-agnostic P(S, ¬C | X, g), no mask"),
        Task("evaluator_merged", "merged", "object", False, "the paper's merged-cloud evaluator (reference form)"),
    ]
}
