"""TEMPORARY shim until main's geometry.working_mode_mask lands (deleted after merging main)."""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..model import NOMINAL_POSE


def working_mode_mask(params, poses, J_a=None):
    if J_a is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            J_a = geometry.actuation_jacobian(params, poses)
    finite = np.isfinite(J_a).all(axis=(1, 2))
    sign = np.zeros(poses.shape[0])
    sign[finite] = np.sign(np.linalg.det(J_a[finite, :3, :3]))
    nominal = np.sign(np.linalg.det(geometry.actuation_jacobian(params, NOMINAL_POSE[None])[0, :3, :3]))
    return sign == nominal


def regular_mask(params, poses, max_condition, J_a=None, *, working_mode="nominal"):
    if J_a is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            J_a = geometry.actuation_jacobian(params, poses)
    ok = geometry.regular_mask(params, poses, max_condition, J_a)
    return ok & working_mode_mask(params, poses, J_a) if working_mode == "nominal" else ok
