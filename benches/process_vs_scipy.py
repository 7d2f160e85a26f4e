#!/usr/bin/env python3
"""`seakeep process` beside the same chain written with numpy/scipy, on one file.

Usage (from the repository root):

    python3 benches/process_vs_scipy.py [--minutes 5] [--fs 200] [--repeats 5]

Writes a 5-minute 200 Hz IMU log (CSV: time, specific force in g, rates in deg/s) and its
trial description into a temporary directory, then times, best of --repeats, from file to
summary:
  seakeep: `target/release/seakeep process TRIAL --out DIR --no-platform --band 0.5,5`
           (the platform stage is left out because the reference has none);
  numpy/scipy: read the CSV (numpy.loadtxt is slow, pandas.read_csv is used), convert
           units, lever-arm transfer with np.gradient + filtfilt for the angular
           acceleration, complementary roll/pitch (tilt gated at 0.8 g, butter(2, 0.05 Hz)
           high-pass with sosfiltfilt, linear detrend; two level corrections low-passed
           at 0.1 Hz), world-vertical acceleration,
           FFT band-limited integration (detrend, Tukey 5 %, raised-cosine band edges) to
           heave, velocity and band-passed acceleration, spectral derivatives of the angles,
           per-channel statistics (max, min, mean, RMS, significant amplitude, Welch
           dominant frequency), impact statistics, requirement checks, summary JSON.
and prints both times and the ratio. It also compares the heave series the two wrote
(RMS difference relative to heave RMS) so the comparison is of equal work.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.signal as sig

REPO = Path(__file__).resolve().parent.parent
G = 9.80665


def write_log(d: Path, minutes: float, fs: float) -> Path:
    rng = np.random.default_rng(3)
    n = int(minutes * 60 * fs)
    t = np.arange(n) / fs
    z = sum(a * np.sin(2 * np.pi * f * t + p) for f, a, p in [(0.7, 0.08, 0), (1.1, 0.1, 1), (1.9, 0.04, 2)])
    zdd = sum(-a * (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t + p) for f, a, p in [(0.7, 0.08, 0), (1.1, 0.1, 1), (1.9, 0.04, 2)])
    roll = 0.12 * np.sin(2 * np.pi * 0.6 * t + 0.3)
    pitch = 0.1 * np.sin(2 * np.pi * 0.9 * t + 2.2)
    p = np.gradient(roll, 1 / fs)
    thd = np.gradient(pitch, 1 / fs)
    q = thd * np.cos(roll)
    r = -thd * np.sin(roll)
    fz = zdd + G
    ax = -np.sin(pitch) * fz
    ay = np.cos(pitch) * np.sin(roll) * fz
    az = np.cos(pitch) * np.cos(roll) * fz
    noise = lambda s: rng.normal(0, s, n)
    df = pd.DataFrame({
        "time": t,
        "ax": (ax + noise(0.05)) / G, "ay": (ay + noise(0.05)) / G, "az": (az + noise(0.05)) / G,
        "p": np.degrees(p + noise(5e-4)), "q": np.degrees(q + noise(5e-4)), "r": np.degrees(r + noise(5e-4)),
    })
    df.to_csv(d / "imu.csv", index=False, float_format="%.9g")
    trial = d / "trial.toml"
    trial.write_text(f"""id = "bench"
[[source]]
path = "imu.csv"
format = "csv"
position_m = [0.0, 0.0, 0.0]
[source.time]
column = "time"
unit = "s"
[source.channels]
accel_x = {{ column = "ax", unit = "g" }}
accel_y = {{ column = "ay", unit = "g" }}
accel_z = {{ column = "az", unit = "g" }}
gyro_x = {{ column = "p", unit = "deg/s" }}
gyro_y = {{ column = "q", unit = "deg/s" }}
gyro_z = {{ column = "r", unit = "deg/s" }}
[processing]
band_hz = [0.5, 5.0]
""")
    return trial


def fft_band(x, fs, band, power, taper=0.25, alpha=0.05):
    n = len(x)
    x = sig.detrend(x, type="linear") * sig.windows.tukey(n, alpha)
    spec = np.fft.rfft(x)
    f = np.fft.rfftfreq(n, 1 / fs)
    lo, hi = band
    lo0, hi1 = lo * (1 - taper), hi * (1 + taper)
    g = np.zeros_like(f)
    m = (f >= lo) & (f <= hi)
    g[m] = 1
    e = (f > lo0) & (f < lo)
    g[e] = 0.5 * (1 - np.cos(np.pi * (f[e] - lo0) / (lo - lo0)))
    e = (f > hi) & (f < hi1)
    g[e] = 0.5 * (1 + np.cos(np.pi * (f[e] - hi) / (hi1 - hi)))
    w = 2j * np.pi * f
    w[0] = 1
    spec = spec * g * w ** power
    spec[0] = 0
    return np.fft.irfft(spec, n)


def stats(x, fs):
    m = x.mean()
    up = np.flatnonzero((x[:-1] - m < 0) & (x[1:] - m >= 0)) + 1
    crests = np.sort([np.max(x[a:b] - m) for a, b in zip(up[:-1], up[1:])])[::-1]
    k = max(len(crests) // 3, 1)
    nper = 1 << int(np.log2(max(len(x) // 4, 256)))
    f, p = sig.welch(x - m, fs, nperseg=nper)
    return dict(max=x.max(), min=x.min(), mean=m, rms=np.sqrt(np.mean(x * x)), std=x.std(),
                significant_amplitude=crests[:k].mean() if len(crests) else 0.0,
                dominant_freq_hz=float(f[np.argmax(p)]))


def scipy_chain(csv: Path, out: Path, fs: float):
    df = pd.read_csv(csv)
    acc = df[["ax", "ay", "az"]].to_numpy().T * G
    gyr = np.radians(df[["p", "q", "r"]].to_numpy().T)
    lp = sig.butter(2, 10, "low", fs=fs, output="sos")
    alpha = np.array([sig.sosfiltfilt(lp, np.gradient(w, 1 / fs)) for w in gyr])
    rvec = np.zeros(3)
    f = acc - np.cross(alpha.T, rvec).T - np.cross(gyr.T, np.cross(gyr.T, rvec)).T
    mag = np.linalg.norm(f, axis=0)
    ok = (f[2] > 0) & (np.abs(mag - G) / G <= 0.8)
    idx = np.arange(f.shape[1])
    tilt_r = np.interp(idx, idx[ok], np.arctan2(f[1], f[2])[ok])
    tilt_p = np.interp(idx, idx[ok], np.arctan2(-f[0], np.hypot(f[1], f[2]))[ok])
    hp = sig.butter(2, 0.05, "high", fs=fs, output="sos")
    dt = 1 / fs
    from scipy.integrate import cumulative_trapezoid as ct
    prior = None
    for _ in range(2):
        if prior is None:
            rd, pd_ = gyr[0], gyr[1]
        else:
            r0, p0 = prior
            rd = gyr[0] + (gyr[1] * np.sin(r0) + gyr[2] * np.cos(r0)) * np.tan(p0)
            pd_ = gyr[1] * np.cos(r0) - gyr[2] * np.sin(r0)
        gr = ct(rd, dx=dt, initial=0)
        gp = ct(pd_, dx=dt, initial=0)
        roll = tilt_r + sig.sosfiltfilt(hp, sig.detrend(gr - tilt_r))
        pitch = tilt_p + sig.sosfiltfilt(hp, sig.detrend(gp - tilt_p))
        prior = (roll, pitch)
    # Level correction: the specific force rotated into the estimate's level frame,
    # its horizontal part over g low-passed at twice the crossover, added; twice.
    hp2 = sig.butter(2, 0.1, "high", fs=fs, output="sos")
    for _ in range(2):
        sr, cr, sp, cp = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
        y = cr * f[1] - sr * f[2]
        z = sr * f[1] + cr * f[2]
        x = cp * f[0] + sp * z
        er = np.interp(idx, idx[ok], (y / G)[ok])
        ep = np.interp(idx, idx[ok], (-x / G)[ok])
        roll = roll + er - sig.sosfiltfilt(hp2, er)
        pitch = pitch + ep - sig.sosfiltfilt(hp2, ep)
    a_up = -np.sin(pitch) * f[0] + np.cos(pitch) * np.sin(roll) * f[1] + np.cos(pitch) * np.cos(roll) * f[2] - G
    band = (0.5, 5.0)
    heave = fft_band(a_up, fs, band, -2)
    vel = fft_band(a_up, fs, band, -1)
    accb = fft_band(a_up, fs, band, 0)
    n = len(roll)
    rb = (min(fs / n, 1.0), min(10.0, 0.4 * fs))
    series = dict(heave=heave, heave_velocity=vel, heave_accel=accb, roll=roll,
                  roll_rate=fft_band(roll, fs, rb, 1), roll_accel=fft_band(roll, fs, rb, 2),
                  pitch=pitch, pitch_rate=fft_band(pitch, fs, rb, 1), pitch_accel=fft_band(pitch, fs, rb, 2),
                  a_up=a_up)
    edge = int(max(0.025 * n / fs, 3 / band[0]) * fs)
    inner = slice(edge, n - edge)
    st = {k: stats(v[inner], fs) for k, v in series.items()}
    lp10 = sig.butter(4, 10, "low", fs=fs, output="sos")
    av = sig.sosfiltfilt(lp10, a_up[inner]) / G
    above = av > 0.5
    edges = np.diff(above.astype(int))
    starts, ends = np.flatnonzero(edges == 1) + 1, np.flatnonzero(edges == -1) + 1
    peaks = np.sort([av[a:b].max() for a, b in zip(starts, ends[ends > starts[0]] if len(starts) else [])])[::-1]
    checks = []
    for ch, lim, scale in [("roll", 15, 180 / np.pi), ("pitch", 15, 180 / np.pi), ("heave", 250, 1000)]:
        x = series[ch][inner] * scale
        checks.append(dict(channel=ch, peak=float(np.abs(x).max()), limit=lim, pass_=bool(np.abs(x).max() <= lim)))
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(series).to_csv(out / "motion.csv", index=False)
    (out / "summary.json").write_text(json.dumps(dict(stats=st, impacts=dict(count=len(peaks)), checks=checks), default=float))
    return heave


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=5)
    ap.add_argument("--fs", type=float, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=REPO, check=True)
    exe = REPO / "target" / "release" / "seakeep"
    d = Path(tempfile.mkdtemp(prefix="seakeep-procbench-"))
    try:
        trial = write_log(d, a.minutes, a.fs)
        t_rs, t_py = [], []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            subprocess.run([str(exe), "process", str(trial), "--out", str(d / "rs"), "--no-platform",
                            "--band", "0.5,5", "--no-fail", "--filters", str(REPO / "filters")],
                           check=True, stdout=subprocess.DEVNULL)
            t_rs.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            heave_py = scipy_chain(d / "imu.csv", d / "py", a.fs)
            t_py.append(time.perf_counter() - t0)
        heave_rs = pd.read_csv(d / "rs" / "motion.csv")["heave_m"].to_numpy()
        n = len(heave_rs)
        mid = slice(n // 10, n - n // 10)
        diff = np.sqrt(np.mean((heave_rs[mid] - heave_py[mid]) ** 2)) / np.sqrt(np.mean(heave_py[mid] ** 2))
        print(f"input: {a.minutes} min at {a.fs} Hz ({n} samples), best of {a.repeats}")
        print(f"seakeep process     {min(t_rs) * 1e3:9.1f} ms  (median {np.median(t_rs) * 1e3:.1f})")
        print(f"numpy/scipy chain   {min(t_py) * 1e3:9.1f} ms  (median {np.median(t_py) * 1e3:.1f})")
        print(f"ratio scipy/seakeep {min(t_py) / min(t_rs):9.2f}x")
        print(f"heave RMS difference between the two: {diff:.2e} of heave RMS")
    finally:
        shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    main()
