#!/usr/bin/env python3
"""Golden-file generator for the Rust aided INS / RTS smoother (``src/motion/ins/``).

What it makes
-------------
Two deterministic JSON golden files, produced by the reference Python package
``smsfusion`` (PyPI, MIT licence, version pinned below):

``golden/ins_aided.json``
    60 s at 100 Hz of a body rolling, pitching, yawing and heaving
    sinusoidally while surging at 1.5 m/s, NED navigation frame, FRD body
    frame.  IMU specific force and angular rate are computed analytically from
    the truth, then constant biases and seeded white noise are added.  Aiding
    at 10 Hz: 3D position of a GNSS antenna on a lever arm, 3D velocity and
    heading; once per second also the gravity-reference pseudo-measurement.
    Runs ``smsfusion.AidedINS`` (15-state error filter, accelerometer bias
    estimated, warm start) inside ``smsfusion.FixedIntervalSmoother``.

``golden/ins_vru.json``
    60 s at 100 Hz of a (non-surging) body in the ENU navigation frame with a
    FLU body frame (seakeep's convention), no external aiding: runs
    ``smsfusion.VRU`` (12-state error filter, zero-position / zero-velocity
    pseudo-measurements with its default variances, cold start = vertical
    alignment from the first accelerometer sample) inside the smoother.

Each file holds the parameters, the full IMU and aiding inputs, the truth and
the reference outputs (forward a-posteriori state and diagonal of P, and the
smoothed state and diagonal of the smoothed P) at every 10th sample.  Floats
are written with Python's shortest round-trip ``repr`` so they parse back to
the identical binary64 values (serde_json ``float_roundtrip``).

How to run
----------
::

    pip install smsfusion==1.9.1 numpy scipy
    python3 tests/golden/gen_ins.py   # writes tests/golden/ins_aided.json, ins_vru.json (~15 s)
    python3 gen_ins.py --time     # only times smsfusion on 300 s at 100 Hz (~1 min)

``--time`` prints smsfusion's wall time per sample (forward AidedINS update
inside the smoother, and the backward RTS sweep) on a 300 s, 100 Hz input
made by the same generator, to compare with
``cargo run --release --example speed``.

smsfusion version used for the committed golden files: 1.9.1
(numpy 2.4, numba 0.68, CPython 3.11).
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from importlib.metadata import version as _pkg_version
from pathlib import Path

import numpy as np
import smsfusion as sf
from smsfusion._transforms import (
    _euler_from_quaternion,
    _inv_angular_matrix_from_euler,
    _quaternion_from_euler,
    _rot_matrix_from_euler,
)

SMSFUSION_VERSION = "1.9.1"
FS = 100.0
G = 9.80665
STRIDE = 10  # outputs stored at every STRIDE-th sample
AID_EVERY = 10  # 10 Hz aiding
GREF_EVERY = 100  # 1 Hz gravity-reference aiding (aided case)

ERR_ACC = {"N": 0.0007, "B": 0.0005, "tau_cb": 50.0}  # (m/s^2)/sqrt(Hz), m/s^2, s
ERR_GYRO = {"N": 0.00005, "B": 0.00005, "tau_cb": 50.0}  # (rad/s)/sqrt(Hz), rad/s, s


def truth(n: int, fs: float, surge: float, nav_frame: str):
    """Analytic truth: position, velocity, acceleration, Euler angles and rates.

    Euler angles are smsfusion's ZYX (roll, pitch, yaw) of body relative to the
    navigation frame; the returned body rates are ``T^-1(euler) @ euler_dot``.
    """
    t = np.arange(n) / fs
    # (amplitude, angular frequency, phase)
    ang = [
        (np.radians(6.0), 2 * np.pi / 9.0, 0.0),  # roll
        (np.radians(3.0), 2 * np.pi / 7.0, 0.7),  # pitch
        (np.radians(4.0), 2 * np.pi / 23.0, 0.2),  # yaw (around offset)
    ]
    yaw0 = np.radians(35.0)
    lin = [
        (0.40, 2 * np.pi / 11.0, 0.3),  # x
        (0.60, 2 * np.pi / 13.0, 1.1),  # y
        (1.20, 2 * np.pi / 8.0, 0.5),  # z (heave)
    ]
    eul = np.zeros((n, 3))
    deul = np.zeros((n, 3))
    for i, (a, w, ph) in enumerate(ang):
        eul[:, i] = a * np.sin(w * t + ph)
        deul[:, i] = a * w * np.cos(w * t + ph)
    eul[:, 2] += yaw0
    pos = np.zeros((n, 3))
    vel = np.zeros((n, 3))
    acc = np.zeros((n, 3))
    for i, (a, w, ph) in enumerate(lin):
        pos[:, i] = a * np.sin(w * t + ph)
        vel[:, i] = a * w * np.cos(w * t + ph)
        acc[:, i] = -a * w * w * np.sin(w * t + ph)
    pos[:, 0] += surge * t
    vel[:, 0] += surge
    g_n = np.array([0.0, 0.0, G]) if nav_frame == "NED" else np.array([0.0, 0.0, -G])
    f_b = np.zeros((n, 3))
    w_b = np.zeros((n, 3))
    R_all = np.zeros((n, 3, 3))
    for k in range(n):
        R = _rot_matrix_from_euler(eul[k])  # body -> nav
        R_all[k] = R
        f_b[k] = R.T @ (acc[k] - g_n)
        w_b[k] = _inv_angular_matrix_from_euler(eul[k]) @ deul[k]
    return t, pos, vel, eul, f_b, w_b, R_all


def imu(f_b, w_b, rng, b_acc, b_gyro):
    """Add constant bias and discrete white noise (std = N * sqrt(fs))."""
    n = len(f_b)
    f = f_b + b_acc + ERR_ACC["N"] * np.sqrt(FS) * rng.standard_normal((n, 3))
    w = w_b + b_gyro + ERR_GYRO["N"] * np.sqrt(FS) * rng.standard_normal((n, 3))
    return f, w


def make_aided(n: int, seed: int = 20261216):
    """Inputs and parameters for the aided (GNSS + heading) NED/FRD case."""
    rng = np.random.default_rng(seed)
    _t, pos, vel, eul, f_b, w_b, R_all = truth(n, FS, surge=1.5, nav_frame="NED")
    b_acc = np.array([0.004, -0.003, 0.006])
    b_gyro = np.array([0.0004, -0.0002, 0.0003])
    f, w = imu(f_b, w_b, rng, b_acc, b_gyro)
    lever = np.array([0.8, -0.3, -1.5])  # antenna, body FRD [m]
    pos_std = np.array([0.05, 0.05, 0.10])
    vel_std = np.array([0.03, 0.03, 0.05])
    head_std = np.radians(0.5)
    idx = np.arange(0, n, AID_EVERY)
    pos_m = np.array([pos[k] + R_all[k] @ lever for k in idx])
    pos_m += pos_std * rng.standard_normal(pos_m.shape)
    vel_m = vel[idx] + vel_std * rng.standard_normal((len(idx), 3))
    head_m = eul[idx, 2] + head_std * rng.standard_normal(len(idx))
    x0 = np.zeros(16)
    x0[0:3] = pos[0] + np.array([0.3, -0.2, 0.1])
    x0[3:6] = vel[0] + np.array([0.05, 0.0, -0.05])
    x0[6:10] = _quaternion_from_euler(eul[0] + np.radians([1.0, -1.0, 2.0]))
    p0 = np.diag(
        [0.5**2] * 3
        + [0.1**2] * 3
        + [np.radians(2.0) ** 2] * 3
        + [0.01**2] * 3
        + [0.001**2] * 3
    )
    params = {
        "fs": FS,
        "g": G,
        "nav_frame": "NED",
        "lever_arm": lever.tolist(),
        "err_acc": ERR_ACC,
        "err_gyro": ERR_GYRO,
        "ignore_bias_acc": False,
        "cold_start": False,
        "cov_smoothing": True,
        "x0": x0.tolist(),
        "P0": p0.tolist(),
    }
    aiding = {
        "index": idx.tolist(),
        "pos": pos_m.tolist(),
        "pos_var": (pos_std**2).tolist(),
        "vel": vel_m.tolist(),
        "vel_var": (vel_std**2).tolist(),
        "head": head_m.tolist(),
        "head_var": float(head_std**2),
        "g_ref_index": np.arange(0, n, GREF_EVERY).tolist(),
        "g_var": [0.1**2] * 3,
    }
    return params, f, w, aiding, (pos, vel, eul, b_acc, b_gyro)


def make_vru(n: int, seed: int = 7):
    """Inputs and parameters for the VRU (pseudo-aiding only) ENU/FLU case."""
    rng = np.random.default_rng(seed)
    _t, pos, vel, eul, f_b, w_b, _R_all = truth(n, FS, surge=0.0, nav_frame="ENU")
    b_acc = np.zeros(3)  # not estimated by the VRU: keep it zero in the truth
    b_gyro = np.array([-0.0003, 0.0005, 0.0002])
    f, w = imu(f_b, w_b, rng, b_acc, b_gyro)
    x0 = np.zeros(16)
    x0[6] = 1.0
    p0 = np.diag([1e-6] * 3 + [1e-6] * 3 + [np.radians(1.0) ** 2] * 3 + [1e-6] * 3)
    params = {
        "fs": FS,
        "g": G,
        "nav_frame": "ENU",
        "lever_arm": [0.0, 0.0, 0.0],
        "err_acc": ERR_ACC,
        "err_gyro": ERR_GYRO,
        "ignore_bias_acc": True,
        "cold_start": True,
        "cov_smoothing": True,
        "x0": x0.tolist(),
        "P0": p0.tolist(),
    }
    aiding = {"vru_pos_var": [1e6] * 3, "vru_vel_var": [1e2] * 3}
    return params, f, w, aiding, (pos, vel, eul, b_acc, b_gyro)


def build_ains(params, vru: bool):
    common = {
        "fs": params["fs"],
        "x0_prior": np.array(params["x0"]),
        "P0_prior": np.array(params["P0"]),
        "err_acc": params["err_acc"],
        "err_gyro": params["err_gyro"],
        "g": params["g"],
        "nav_frame": params["nav_frame"],
        "cold_start": params["cold_start"],
    }
    if vru:
        return sf.VRU(**common)
    return sf.AidedINS(
        lever_arm=np.array(params["lever_arm"]),
        ignore_bias_acc=params["ignore_bias_acc"],
        **common,
    )


def run(params, f, w, aiding, vru: bool, store: bool = True):
    """Run forward filter inside the smoother; return (forward x, P diag), smoothed."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        smoother = sf.FixedIntervalSmoother(
            build_ains(params, vru), cov_smoothing=params["cov_smoothing"]
        )
    n = len(f)
    aid_at = {k: j for j, k in enumerate(aiding.get("index", []))}
    gref_at = set(aiding.get("g_ref_index", []))
    xf, pf = [], []
    t0 = time.perf_counter()
    for k in range(n):
        if vru:
            smoother.update(f[k], w[k], degrees=False)
        else:
            kw = {}
            if k in aid_at:
                j = aid_at[k]
                kw.update(
                    pos=aiding["pos"][j],
                    pos_var=aiding["pos_var"],
                    vel=aiding["vel"][j],
                    vel_var=aiding["vel_var"],
                    head=aiding["head"][j],
                    head_var=aiding["head_var"],
                    head_degrees=False,
                )
            if k in gref_at:
                kw.update(g_ref=True, g_var=aiding["g_var"])
            smoother.update(f[k], w[k], degrees=False, **kw)
        if store and k % STRIDE == 0:
            xf.append(smoother.ains.x)
            pf.append(np.diag(smoother.ains.P).copy())
    t1 = time.perf_counter()
    # smsfusion's sweep updates its buffers in place: keep a copy for
    # reference_noise() (outside the timed region).
    snapshot = None
    if store:
        snapshot = {
            name: [np.array(v, copy=True) for v in getattr(smoother, name)]
            for name in ("_x_buf", "_dx_buf", "_P_buf", "_P_prior_buf", "_phi_buf")
        }
    t1b = time.perf_counter()
    xs = smoother.x
    ps = smoother.P
    t2 = time.perf_counter()
    return np.array(xf), np.array(pf), xs, ps, (t1 - t0, t2 - t1b), snapshot


def _reset(x, ddx):
    """smsfusion's error injection (for the re-implemented sweep below)."""
    x = x.copy()
    da = ddx[6:9]
    dq = np.concatenate(([2.0], da)) / np.sqrt(4.0 + da @ da)
    qa, qb = x[6:10], dq
    q = np.concatenate(
        (
            [qa[0] * qb[0] - qa[1:] @ qb[1:]],
            qa[0] * qb[1:] + qb[0] * qa[1:] + np.cross(qa[1:], qb[1:]),
        )
    )
    x[0:6] += ddx[0:6]
    x[6:10] = q / np.linalg.norm(q)
    x[13:16] += ddx[-3:]
    if ddx.size == 15:
        x[10:13] += ddx[9:12]
    return x


def reference_noise(buf, xs, ps, idx):
    """Rounding sensitivity of smsfusion's RTS sweep.

    Re-runs the backward sweep in plain numpy with the explicit inverse of
    P_prior replaced by a Jacobi-scaled linear solve (same maths, different
    rounding) and returns the largest deviation from smsfusion's own output,
    measured like the Rust tests do: states relative to each component's range,
    P diagonal relative.  With an ill-conditioned P_prior (VRU: cond ~ 1e11)
    this bounds how closely any re-implementation can agree with smsfusion.
    """
    x = [v.copy() for v in buf["_x_buf"]]
    dx = [v.copy() for v in buf["_dx_buf"]]
    P, Pp, phi = buf["_P_buf"], buf["_P_prior_buf"], buf["_phi_buf"]
    n = len(x)
    Ps = P[-1].copy()
    pd = np.zeros((n, Ps.shape[0]))
    pd[-1] = np.diag(Ps)
    for k in range(n - 2, -1, -1):
        d = np.sqrt(np.diag(Pp[k + 1]))
        M = Pp[k + 1].T / np.outer(d, d)
        A = (np.linalg.solve(M, (phi[k] @ P[k].T) / d[:, None]) / d[:, None]).T
        ddx = A @ dx[k + 1]
        dx[k] = dx[k] + ddx
        Ps = P[k] + A @ (Ps - Pp[k + 1]) @ A.T
        pd[k] = np.diag(Ps)
        x[k] = _reset(x[k], ddx)
    x = np.array(x)
    comps = [
        c for c in list(range(6)) + list(range(10, 16)) if np.abs(xs[idx, c]).max() > 0
    ]
    rel_state = max(
        np.abs(x[idx, c] - xs[idx, c]).max() / np.abs(xs[idx, c]).max() for c in comps
    )
    p_ref = np.array([np.diag(ps[k]) for k in idx])
    rel_p = np.max(np.abs(pd[idx] - p_ref) / np.abs(p_ref))
    return {"smoothed_state_rel": float(rel_state), "smoothed_P_diag_rel": float(rel_p)}


def golden(name: str, params, f, w, aiding, tru, vru: bool, out_dir: Path):
    xf, pf, xs, ps, _, buf = run(params, f, w, aiding, vru)
    n = len(f)
    idx = np.arange(0, n, STRIDE)
    pos, vel, eul, b_acc, b_gyro = tru
    eul_f = np.array([_euler_from_quaternion(x[6:10]) for x in xf])
    eul_s = np.array([_euler_from_quaternion(xs[k, 6:10]) for k in idx])
    doc = {
        "meta": {
            "generator": "gen_ins.py",
            "smsfusion_version": SMSFUSION_VERSION,
            "case": name,
            "state_layout": "x = [pos(3), vel(3), q_wxyz body->nav (4), b_acc(3), b_gyro(3)]",
            "P_layout": "ignore_bias_acc: [dp, dv, da, dbg] (12) else [dp, dv, da, dba, dbg] (15)",
            "stride": STRIDE,
            "n_samples": n,
        },
        "reference_noise": reference_noise(buf, xs, ps, idx),
        "params": params,
        "inputs": {"f_imu": f.tolist(), "w_imu": w.tolist(), "aiding": aiding},
        "truth": {
            "index": idx.tolist(),
            "pos": pos[idx].tolist(),
            "vel": vel[idx].tolist(),
            "euler": eul[idx].tolist(),
            "bias_acc": b_acc.tolist(),
            "bias_gyro": b_gyro.tolist(),
        },
        "forward": {
            "index": idx.tolist(),
            "x": xf.tolist(),
            "euler": eul_f.tolist(),
            "P_diag": pf.tolist(),
        },
        "smoothed": {
            "index": idx.tolist(),
            "x": xs[idx].tolist(),
            "euler": eul_s.tolist(),
            "P_diag": np.array([np.diag(ps[k]) for k in idx]).tolist(),
        },
    }
    path = out_dir / f"{name}.json"
    path.write_text(json.dumps(doc, separators=(",", ":")))
    print(
        f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB), reference noise {doc['reference_noise']}"
    )


def time_smsfusion(seconds: float = 300.0):
    n = int(seconds * FS)
    # warm-up (numba JIT compilation) on a short run
    p, f, w, a, _ = make_aided(500)
    run(p, f, w, a, vru=False, store=False)
    p, f, w, a, _ = make_aided(n)
    _, _, _, _, (t_fwd, t_bwd), _ = run(p, f, w, a, vru=False, store=False)
    print(
        f"smsfusion {SMSFUSION_VERSION} aided INS, {n} samples: forward "
        f"{1e9 * t_fwd / n:.0f} ns/sample, RTS {1e9 * t_bwd / n:.0f} ns/sample, "
        f"total {1e9 * (t_fwd + t_bwd) / n:.0f} ns/sample"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--time", action="store_true", help="only time smsfusion on 300 s at 100 Hz"
    )
    ap.add_argument("--out", default=str(Path(__file__).parent))
    args = ap.parse_args()
    installed = _pkg_version("smsfusion")
    if installed != SMSFUSION_VERSION:
        print(
            f"warning: smsfusion {installed} installed, golden files expect {SMSFUSION_VERSION}"
        )
    if args.time:
        time_smsfusion()
        return
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = int(60 * FS)
    p, f, w, a, tru = make_aided(n)
    golden("ins_aided", p, f, w, a, tru, vru=False, out_dir=out)
    p, f, w, a, tru = make_vru(n)
    golden("ins_vru", p, f, w, a, tru, vru=True, out_dir=out)


if __name__ == "__main__":
    main()
