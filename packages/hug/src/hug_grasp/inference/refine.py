"""Test-time refinement: sampled grasps fitted to the observed surface (``--refine``).

A sampled grasp carries the kind of hand the model learned (grasp type, approach, aperture), but
a model trained on little data places it a few centimetres off the object, and the benchmark's
open-loop protocol drops a hand that closes on air. Refinement keeps the sample's shape and
moves it onto what the camera saw. Each of the K grasps gets a small rigid correction
(δt metres, δω axis-angle radians, applied about the palm centre) and one extra bend c_f per
finger (radians at the MCP, shared by its three joints about their anatomical bend axes,
conventions.md §9), found by ``iterations`` Adam steps on

    E = contact + w_pen · penetration + w_sup · support + prior,

all terms in metres (camera frame), from the crop's points alone (no object model):

- **contact**: mean of the thumb tip's distance and the two nearest other fingertips' distances
  to the clicked object's observed points (``inference/support.py``), as the benchmark's
  fingertip contact error;
- **penetration**: hand points (the 21 landmarks, the bones' midpoints and the palm centre) that
  project onto the depth map and lie between ``tolerance_m`` and ``band_m`` behind the observed
  surface, summed over the points by how deep they are (farther behind may be wrapping round
  the object's hidden side, and is not penalised; ``inference/ranking.py`` scores the same band);
- **support**: hand points closer than ``clearance_m`` to the support plane, or under it, by how
  much;
- **prior**: (|δt| / σ_t)² + (|δω| / σ_ω)² + Σ_f (c_f / σ_c)², scaled by ``w_prior`` metres, so a
  grasp moves only as far as the surface asks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import CanonicalHand

# Landmark rows (OpenPose) of the fingertips, and the joints (1..15, MANO order) of each finger.
THUMB_TIP, OTHER_TIPS = 4, (8, 12, 16, 20)
FINGER_JOINTS = ((1, 2, 3), (4, 5, 6), (7, 8, 9), (10, 11, 12), (13, 14, 15))
# Parent landmark of each landmark (OpenPose chains: wrist -> 1..4, wrist -> 5..8, ...).
BONE_PARENTS = (0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 0, 13, 14, 15, 0, 17, 18, 19)


@dataclass(frozen=True)
class RefineParams:
    iterations: int = 60
    learning_rate: float = 0.05  # Adam, on the variables scaled by their σ
    sigma_t_m: float = 0.03
    sigma_rot_rad: float = 0.3
    sigma_bend_rad: float = 0.4
    w_prior_m: float = 0.005
    w_penetration: float = 1.0
    w_support: float = 1.0
    tolerance_m: float = 0.005
    band_m: float = 0.03
    clearance_m: float = 0.005
    complete: bool = True  # mirror the visible surface to a back half (contact and hull)
    rigid_only: bool = False


def _axis_angle(w: torch.Tensor) -> torch.Tensor:
    """(..., 3) rotation vectors -> (..., 3, 3) matrices (Rodrigues; smooth at 0)."""
    theta2 = (w * w).sum(-1, keepdim=True)[..., None]
    theta = torch.sqrt(theta2 + 1e-12)
    x, y, z = w.unbind(-1)
    o = torch.zeros_like(x)
    k = torch.stack([o, -z, y, z, o, -x, -y, x, o], -1).reshape(*w.shape[:-1], 3, 3)
    eye = torch.eye(3, dtype=w.dtype).expand_as(k)
    return eye + torch.sin(theta) / theta * k + (1 - torch.cos(theta)) / (theta2 + 1e-12) * (k @ k)


class GraspRefiner:
    """Refines grasps of the canonical hand ``hand`` against one view's observation."""

    def __init__(self, hand: CanonicalHand, params: RefineParams | None = None) -> None:
        self.params = params or RefineParams()
        self.kin = HandKinematics(hand, dtype=torch.float64)
        frames = torch.as_tensor(np.asarray(hand["anatomy_frames"], np.float64))  # columns b, u, l
        self.bend_axes = frames[:, :, 2] / frames[:, :, 2].norm(dim=1, keepdim=True)  # (15, 3)
        self.palm_offset = torch.as_tensor(
            np.asarray(hand["palm_origin"], np.float64) - np.asarray(hand["rest_joints"], np.float64)[0]
        )
        self.finger_of_joint = torch.tensor([f for f, joints in enumerate(FINGER_JOINTS) for _ in joints])

    def _pose(self, wrist, R, fingers, dt, dw, bend):
        """The corrected grasps' wrist, rotation, finger rotations and hand points (K, 42, 3)."""
        dR = _axis_angle(dw)
        centre = wrist + (R @ self.palm_offset[:, None])[..., 0]
        R2 = dR @ R
        wrist2 = centre + dt - (R2 @ self.palm_offset[:, None])[..., 0]
        extra = _axis_angle(bend[:, self.finger_of_joint, None] * self.bend_axes)  # (K, 15, 3, 3)
        fingers2 = fingers @ extra
        lm = self.kin(wrist2, R2, fingers2)
        mid = 0.5 * (lm[:, 1:] + lm[:, list(BONE_PARENTS)])
        palm = (wrist2 + (R2 @ self.palm_offset[:, None])[..., 0])[:, None]
        return wrist2, R2, fingers2, lm, torch.cat([lm, mid, palm], 1)

    def refine(
        self,
        grasps: dict[str, np.ndarray],
        object_points: np.ndarray,
        depth: np.ndarray,
        K: np.ndarray,
        support: tuple[np.ndarray, float] | None,
    ) -> dict[str, np.ndarray]:
        """``grasps`` (camera frame: wrist_position (K, 3), wrist_rotation (K, 3, 3),
        finger_rotations (K, 15, 3, 3)) refined against the object's observed points (P, 3),
        the view's depth (H, W) metres and intrinsics, and the support plane (unit normal n
        toward the camera, offset d: n·x = d on it) when known. Returns the same keys plus
        ``landmarks``."""
        p = self.params
        wrist = torch.as_tensor(grasps["wrist_position"], dtype=torch.float64)
        R = torch.as_tensor(grasps["wrist_rotation"], dtype=torch.float64)
        fingers = torch.as_tensor(grasps["finger_rotations"], dtype=torch.float64)
        obj = torch.as_tensor(object_points, dtype=torch.float64)
        depth_t = torch.as_tensor(depth, dtype=torch.float64)
        back_z = None
        if p.complete:  # the object's hidden half: the visible one mirrored about its silhouette depth
            back_z = float(torch.quantile(obj[:, 2], 0.95))
            obj = torch.cat([obj, torch.cat([obj[:, :2], 2 * back_z - obj[:, 2:]], 1)])
        h, w = depth.shape
        fx, fy, cx, cy = float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])
        n = len(wrist)
        a = torch.zeros(n, 3, dtype=torch.float64, requires_grad=True)  # δt / σ_t
        b = torch.zeros(n, 3, dtype=torch.float64, requires_grad=True)  # δω / σ_ω
        c = torch.zeros(n, 5, dtype=torch.float64, requires_grad=True)  # bend / σ_c
        opt = torch.optim.Adam([a, b, c], lr=p.learning_rate)
        for _ in range(p.iterations):
            opt.zero_grad()
            *_, lm, pts = self._pose(
                wrist, R, fingers, a * p.sigma_t_m, b * p.sigma_rot_rad, c * p.sigma_bend_rad
            )
            tip_d = torch.cdist(lm[:, [THUMB_TIP, *OTHER_TIPS]], obj[None].expand(n, -1, -1)).min(-1).values
            contact = 0.5 * (tip_d[:, 0] + tip_d[:, 1:].topk(2, largest=False).values.mean(1))
            z = pts[..., 2]
            with torch.no_grad():  # which depth pixel each hand point lies on
                safe = torch.where(z > 1e-6, z, torch.ones_like(z))
                u = torch.round(fx * pts[..., 0] / safe + cx).long()
                v = torch.round(fy * pts[..., 1] / safe + cy).long()
                seen = (z > 1e-6) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
                surface = depth_t[v.clamp(0, h - 1), u.clamp(0, w - 1)]
                seen &= surface > 0
            behind = z - surface
            if back_z is None:
                in_band = seen & (behind > p.tolerance_m) & (behind < p.band_m)
            else:  # inside the hull [D, 2 back_z - D] of each object pixel
                in_band = seen & (behind > p.tolerance_m) & (z < 2 * back_z - surface)
            penetration = torch.where(in_band, behind - p.tolerance_m, torch.zeros_like(z)).sum(1)
            energy = contact + p.w_penetration * penetration
            if support is not None:
                normal = torch.as_tensor(support[0], dtype=torch.float64)
                height = pts @ normal - support[1]
                energy = energy + p.w_support * torch.relu(p.clearance_m - height).sum(1)
            if p.rigid_only:
                c.data.zero_()
            prior = (a * a).sum(1) + (b * b).sum(1) + (c * c).sum(1)
            (energy + p.w_prior_m * prior).sum().backward()
            opt.step()
        with torch.no_grad():
            wrist2, R2, fingers2, lm, _ = self._pose(
                wrist, R, fingers, a * p.sigma_t_m, b * p.sigma_rot_rad, c * p.sigma_bend_rad
            )
        return {
            "wrist_position": wrist2.numpy(),
            "wrist_rotation": R2.numpy(),
            "finger_rotations": fingers2.numpy(),
            "landmarks": lm.numpy(),
        }
