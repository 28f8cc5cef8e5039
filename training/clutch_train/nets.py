"""The networks: a PointNet++-style cloud encoder run once per observation, a light
per-grasp head that gathers the encoder's local features at the gripper's points, the VAE
grasp sampler, and the paper's merged-cloud evaluator as the reference form.

Frames: every cloud is centred on the target's centroid before it reaches a network; grasps
are 4×4 poses in that centred frame (approach +z, fingers closing along x, palm at the origin).
"""

import torch
from torch import nn

# Control points of the gripper (grasp frame, m), as kinematics::gripper::CONTROL_POINTS.
CONTROL_POINTS = [
    [0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0],
    [0.05268743, -0.00005996, 0.07527314],
    [-0.05268743, 0.00005996, 0.07527314],
    [0.05268743, -0.00005996, 0.10527314],
    [-0.05268743, 0.00005996, 0.10527314],
]
# The same points with the hand turned half a turn about its approach axis.
SYMMETRIC = [0, 1, 3, 2, 5, 4]


def gripper_points() -> torch.Tensor:
    """Points of the open hand (grasp frame, m) at which the head reads the cloud: the finger
    pads, the space between the fingers, the hand's body and the wrist behind it."""
    pts = []
    for x in (-0.04, 0.04):
        for z in (0.065, 0.085, 0.105):
            pts.append([x, 0.0, z])
    for x in (-0.02, 0.0, 0.02):
        for z in (0.07, 0.09, 0.11):
            pts.append([x, 0.0, z])
    for x in (-0.09, -0.045, 0.0, 0.045, 0.09):
        for y in (-0.025, 0.025):
            for z in (0.015, 0.05):
                pts.append([x, y, z])
    pts.append([0.0, 0.0, -0.03])
    return torch.tensor(pts, dtype=torch.float32)


def mlp(widths, last_relu=True):
    layers = []
    for i in range(len(widths) - 1):
        layers.append(nn.Linear(widths[i], widths[i + 1]))
        if last_relu or i < len(widths) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def max_over_axis1(h):
    """The max over axis 1 of (N, K, C), as a max-pool over K with N as the channels: tract's
    reduction over a middle axis visits the elements one by one (about 8 ns each, half of an
    encoder's time); its max-pool runs vectorised along C, some thirty times faster."""
    return nn.functional.max_pool2d(h[None], (h.shape[1], 1))[0, :, 0, :]


class Encoder(nn.Module):
    """Set abstraction ×3 on one or more clouds given as flat (B·N, F) points with flat
    indices (offset per cloud). Returns the first level's centres (B, S1, 3) and features
    (B, S1, C1) and the global feature (B, G)."""

    def __init__(self, spec: dict, features: int):
        super().__init__()
        self.s1, self.s2 = spec["centroids1"], spec["centroids2"]
        self.sa1 = mlp([features] + spec["mlp1"])
        self.sa2 = mlp([3 + spec["mlp1"][-1]] + spec["mlp2"])
        self.sa3 = mlp([3 + spec["mlp2"][-1]] + spec["mlp3"])

    def forward(self, points, ctr1, idx1, ctr2, idx2):
        xyz = points[:, :3]
        c1 = xyz[ctr1]  # (B·S1, 3)
        g = points[idx1]  # (B·S1, K1, F)
        g = torch.cat([g[..., :3] - c1.unsqueeze(1), g[..., 3:]], dim=-1)
        f1 = max_over_axis1(self.sa1(g))  # (B·S1, C1)
        c2 = c1[ctr2]
        g = torch.cat([c1[idx2] - c2.unsqueeze(1), f1[idx2]], dim=-1)
        f2 = max_over_axis1(self.sa2(g))  # (B·S2, C2)
        h = self.sa3(torch.cat([c2, f2], dim=-1))
        b = h.shape[0] // self.s2
        glob = max_over_axis1(h.reshape(b, self.s2, -1))
        return c1.reshape(b, self.s1, 3), f1.reshape(b, self.s1, -1), glob


def scaled_squared_distances(p, c, scale: float):
    """scale·|p − c|² for (B,M,P,3) points and (B,S,3) centres → (B,M,P,S), as one matrix
    product of [p, |p|², 1] and scale·[−2c, 1, |c|²]: no tensor of differences, and no
    arithmetic on the (B,M,P,S) result (tract runs broadcast and element-wise operations on
    it element by element, far slower than a product)."""
    b, m, n, _ = p.shape
    pf = p.reshape(b, m * n, 3)
    pn = (pf * pf).sum(-1, keepdim=True)
    cn = (c * c).sum(-1, keepdim=True)
    # The columns of ones computed, not constant: tract's optimiser fails to split a product
    # over a concatenation that holds a constant of the graph's shape.
    left = torch.cat([pf, pn, pn * 0.0 + 1.0], dim=-1) * 2.0  # (B,MP,5)
    right = torch.cat([-2.0 * c, cn * 0.0 + 1.0, cn], dim=-1) * (0.5 * scale)  # (B,S,5)
    return (left @ right.transpose(1, 2)).reshape(b, m, n, -1)


class GraspHead(nn.Module):
    """P(·|cloud, g) for many grasps of one encoded cloud: the hand's points, posed by each
    grasp, gather the first-level features (projected to a narrow width once per cloud) with
    Gaussian weights (σ); a shared MLP per point,
    then the points' features side by side with the global feature and the opening → logit."""

    def __init__(self, spec: dict, c1: int, glob: int, sigma: float):
        super().__init__()
        self.register_buffer("points", gripper_points())
        p = self.points.shape[0]
        self.inv = 1.0 / (2.0 * sigma * sigma)
        width = spec["feature_width"]
        self.project = nn.Linear(c1, width)
        self.per_point = mlp([width + 1 + 3 + 3] + spec["point_mlp"])
        self.glob = mlp([glob, spec["glob_width"]])
        self.out = mlp([p * spec["point_mlp"][-1] + spec["glob_width"]] + spec["head"] + [1], last_relu=False)

    def forward(self, c1, f1, glob, grasps):
        # c1 (B,S,3) f1 (B,S,C) glob (B,G) grasps (B,M,4,4) → logits (B,M)
        rot = grasps[..., :3, :3]
        t = grasps[..., :3, 3]
        p = torch.einsum("bmij,pj->bmpi", rot, self.points) + t.unsqueeze(2)  # (B,M,P,3)
        w = torch.exp(scaled_squared_distances(p, c1, -self.inv))  # (B,M,P,S)
        # The weights' sum rides in the same product as a column of ones beside the features
        # (a reduction of its own over the (B,M,P,S) weights is slow in tract).
        f = self.project(f1)
        gathered = torch.einsum("bmps,bsc->bmpc", w, torch.cat([f, f[..., :1] * 0.0 + 1.0], dim=-1))
        feat, density = gathered[..., :-1], gathered[..., -1:]
        feat = feat / (density + 1e-2)
        b, m, n, _ = p.shape
        # The first layer reads each hand point's own coordinates too, as a column block of
        # its input (computed from p: a constant in the concatenation stops tract's
        # optimiser), so that its bias and ReLU fuse into the product. The input is doubled
        # and the weights halved (exact in floating point): a concatenation feeding a
        # product directly is split by tract into a product per piece and sums of the
        # products, each a pass over the whole output.
        x = torch.cat([feat, torch.log(density + 1e-3), p, p * 0.0 + self.points], dim=-1) * 2.0
        x = x @ (0.5 * self.per_point[0].weight.T) + self.per_point[0].bias
        x = self.per_point[1:](x).reshape(b, m, -1)
        g = self.glob(glob).unsqueeze(1).expand(b, m, -1)
        return self.out(torch.cat([x, g], dim=-1)).squeeze(-1)


class Scorer(nn.Module):
    """Encoder + grasp head: the evaluator, CollisionNet and the single-stage evaluator."""

    def __init__(self, spec: dict, features: int):
        super().__init__()
        self.encoder = Encoder(spec["encoder"], features)
        e = spec["encoder"]
        self.head = GraspHead(spec["head"], e["mlp1"][-1], e["mlp3"][-1], spec["head"]["sigma"])

    def forward(self, points, ctr1, idx1, ctr2, idx2, grasps):
        c1, f1, glob = self.encoder(points, ctr1, idx1, ctr2, idx2)
        return self.head(c1, f1, glob, grasps)


def control_points(grasps):
    """(…, 6, 3) control points of (…, 4, 4) grasps."""
    cp = torch.tensor(CONTROL_POINTS, dtype=grasps.dtype, device=grasps.device)
    return torch.einsum("...ij,pj->...pi", grasps[..., :3, :3], cp) + grasps[..., None, :3, 3]


def quat_to_matrix(q):
    """(…, 4) quaternions (w, x, y, z), normalised here → (…, 3, 3) rotations."""
    q = q / q.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    w, x, y, z = q.unbind(-1)
    return torch.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ],
        dim=-1,
    ).reshape(q.shape[:-1] + (3, 3))


class GraspDecoder(nn.Module):
    """p(g | X_o, z): the cloud's global feature and a latent → quaternion (w,x,y,z) and
    translation (centred frame)."""

    def __init__(self, glob: int, latent: int, widths):
        super().__init__()
        self.net = mlp([glob + latent] + widths + [7], last_relu=False)

    def forward(self, glob, z):
        out = self.net(torch.cat([glob, z], dim=-1))
        q = out[..., :4]
        q = q / q.norm(dim=-1, keepdim=True).clamp_min(1e-8)
        return q, out[..., 4:] * 0.1


class Vae(nn.Module):
    """The VAE grasp sampler: q(z | X_o, g) for training, p(g | X_o, z) for sampling."""

    def __init__(self, spec: dict, features: int):
        super().__init__()
        self.latent = spec["latent"]
        self.encoder = Encoder(spec["encoder"], features)
        glob = spec["encoder"]["mlp3"][-1]
        self.posterior = mlp([glob + 18] + spec["posterior"] + [2 * self.latent], last_relu=False)
        self.decoder = GraspDecoder(glob, self.latent, spec["decoder"])

    def forward(self, points, ctr1, idx1, ctr2, idx2, grasps):
        # grasps (B, M, 4, 4) positives → predicted (B, M, 4, 4), mean and log-variance
        _, _, glob = self.encoder(points, ctr1, idx1, ctr2, idx2)
        b, m = grasps.shape[:2]
        g = glob.unsqueeze(1).expand(b, m, -1)
        cp = control_points(grasps).reshape(b, m, 18)
        stats = self.posterior(torch.cat([g, cp * 10.0], dim=-1))
        mu, logvar = stats[..., : self.latent], stats[..., self.latent :]
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar)
        q, t = self.decoder(g, z)
        return q, t, mu, logvar


class MergedCloudEvaluator(nn.Module):
    """The paper's form: per grasp, the object's points and the gripper's control points in
    one cloud with an indicator feature, encoded from scratch (PointNet: shared MLP, max)."""

    def __init__(self, spec: dict):
        super().__init__()
        self.per_point = mlp([4] + spec["point_mlp"])
        self.out = mlp([spec["point_mlp"][-1]] + spec["head"] + [1], last_relu=False)

    def forward(self, points, grasps):
        # points (B, N, 3), grasps (B, M, 4, 4) → logits (B, M)
        b, m = grasps.shape[:2]
        n = points.shape[1]
        cp = control_points(grasps)  # (B, M, 6, 3)
        obj = points.unsqueeze(1).expand(b, m, n, 3)
        obj = torch.cat([obj, torch.zeros_like(obj[..., :1])], dim=-1)
        hand = torch.cat([cp, torch.ones_like(cp[..., :1])], dim=-1)
        x = torch.cat([obj, hand], dim=2)
        return self.out(self.per_point(x).amax(dim=2)).squeeze(-1)
