"""Moving-least-squares affine deformation, precomputed as fixed weights.

Schaefer, McPhail and Warren's affine MLS deformation (SIGGRAPH 2006) maps a
point v by the affine that best takes the neutral control points p_i to the
frame's q_i, weighted by 1/|p_i - v|^2. For fixed p and v the result is
linear in the q_i: f(v) = sum_j a_j q_j. So the weights a_j of every vertex
and Bezier handle are computed once, when the rig is loaded, and each frame
is one matrix product (plus a fixed offset, below). A vertex on a control point follows it exactly;
vertices and handles move smoothly in between; the path's commands never
change, so the keyframed formats morph it vertex by vertex.
"""

from __future__ import annotations

import numpy as np

#: Relative ridge on the moment matrix: nearly collinear controls (two ear points) leave the
#: affine free across their line; the ridge keeps the neutral shape in that direction. It is
#: added to both sides of the fit (A = (M + rI)^-1 (S + rI)), so the neutral frame is exact.
RIDGE = 1e-3


def mls_weights(vertices: np.ndarray, controls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights (N, K) and offsets (N, 2): ``weights @ moved_controls + offsets`` deforms ``vertices``."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 2)
    p = np.asarray(controls, dtype=float).reshape(-1, 2)
    n, k = len(v), len(p)
    if k == 0:  # bound to nothing: the vertices stay put (a body part, drawn level)
        return np.zeros((n, 0)), v.copy()
    if k == 1:
        return np.ones((n, 1)), v - p[0]
    d2 = ((v[:, None, :] - p[None, :, :]) ** 2).sum(-1)
    out = np.empty((n, k))
    offsets = np.zeros((n, 2))
    on = d2 < 1e-12
    for i in range(n):
        if on[i].any():
            out[i] = on[i] / on[i].sum()
            continue
        w = 1.0 / d2[i]
        total = w.sum()
        centre = (w[:, None] * p).sum(0) / total
        hat = p - centre
        moment = (w[:, None, None] * hat[:, :, None] * hat[:, None, :]).sum(0)
        ridge = RIDGE * np.trace(moment) / 2.0 + 1e-12
        row = (v[i] - centre) @ np.linalg.inv(moment + ridge * np.eye(2))
        out[i] = row @ (w[:, None] * hat).T + w / total
        offsets[i] = ridge * row
    return out, offsets
