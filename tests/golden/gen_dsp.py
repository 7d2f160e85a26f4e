#!/usr/bin/env python3
"""Generate the scipy.signal golden vectors for seakeep's DSP layer.

Run from the repository root (or anywhere):

    python3 tests/golden/gen_dsp.py

Outputs (all in the directory of this script):

    dsp_designs.json           digital + analog filter designs, responses, group delay
    dsp_filtering.json         sosfilt / sosfiltfilt cases (index of the binaries below)
    signal_x.f64               input signal, little-endian float64, 12 000 samples
    sosfilt_<name>.f64         scipy.signal.sosfilt(sos, x)
    sosfiltfilt_<name>.f64     scipy.signal.sosfiltfilt(sos, x)
    dsp_welch.json             scipy.signal.welch cases

Everything is deterministic: the only randomness is numpy.random.default_rng(12345),
and floats are written through json (Python float repr, exact round trip) or as raw
little-endian float64.  Re-running with the same numpy/scipy gives byte-identical files.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np
import scipy
import scipy.signal as sig

OUT = Path(__file__).resolve().parent
SEED = 12345

# ---------------------------------------------------------------------------
# Design tables
# ---------------------------------------------------------------------------
# (family, order, btype, cutoff_hz (list), fs_hz, ripple_db, stopband_db)
PAPER_FS = (100.0, 200.0, 400.0)
PAPER = [
    ("cheby1", 2, "highpass", [0.5], 0.5, None),
    ("cheby1", 2, "lowpass", [5.0], 0.5, None),
    ("cheby1", 2, "bandpass", [0.5, 5.0], 0.5, None),
]

DIGITAL = []
for fs in PAPER_FS:
    for fam, n, bt, fc, rp, rs in PAPER:
        DIGITAL.append((fam, n, bt, fc, fs, rp, rs))

DIGITAL += [
    # --- butter --------------------------------------------------------
    ("butter", 1, "lowpass", [10.0], 100.0, None, None),
    ("butter", 4, "lowpass", [45.0], 100.0, None, None),        # 0.45 fs
    ("butter", 7, "lowpass", [20.0], 200.0, None, None),        # odd order 7
    ("butter", 8, "lowpass", [0.05], 10.0, None, None),         # near DC
    ("butter", 2, "lowpass", [100.0], 1000.0, None, None),
    ("butter", 1, "highpass", [0.1], 50.0, None, None),
    ("butter", 3, "highpass", [0.01], 10.0, None, None),        # near DC
    ("butter", 6, "highpass", [450.0], 1000.0, None, None),     # 0.45 fs
    ("butter", 5, "highpass", [2.0], 200.0, None, None),
    ("butter", 8, "bandpass", [0.5, 5.0], 200.0, None, None),   # order-8 bandpass
    ("butter", 2, "bandpass", [10.0, 12.0], 100.0, None, None), # narrow
    ("butter", 3, "bandpass", [1.0, 400.0], 1000.0, None, None),  # wide
    ("butter", 4, "bandpass", [0.1, 4.5], 10.0, None, None),    # up to 0.45 fs
    ("butter", 2, "bandstop", [49.0, 51.0], 1000.0, None, None),  # narrow notch
    ("butter", 4, "bandstop", [5.0, 40.0], 100.0, None, None),  # wide
    ("butter", 1, "bandstop", [0.2, 3.0], 20.0, None, None),
    ("butter", 6, "bandstop", [30.0, 90.0], 200.0, None, None), # up to 0.45 fs
    # --- cheby1 --------------------------------------------------------
    ("cheby1", 1, "lowpass", [10.0], 100.0, 1.0, None),
    ("cheby1", 3, "lowpass", [0.2], 10.0, 3.0, None),
    ("cheby1", 5, "lowpass", [180.0], 400.0, 0.1, None),        # 0.45 fs
    ("cheby1", 8, "lowpass", [2.0], 500.0, 1.0, None),
    ("cheby1", 1, "highpass", [0.3], 20.0, 0.5, None),
    ("cheby1", 4, "highpass", [45.0], 100.0, 2.0, None),        # 0.45 fs
    ("cheby1", 7, "highpass", [0.05], 10.0, 0.1, None),         # near DC, odd
    ("cheby1", 3, "highpass", [100.0], 1000.0, 3.0, None),
    ("cheby1", 3, "bandpass", [1.0, 3.0], 50.0, 1.0, None),
    ("cheby1", 6, "bandpass", [50.0, 400.0], 1000.0, 0.25, None),  # wide
    ("cheby1", 2, "bandpass", [20.0, 22.0], 200.0, 2.0, None),  # narrow
    ("cheby1", 1, "bandpass", [0.1, 4.5], 10.0, 0.5, None),     # near DC .. 0.45 fs
    ("cheby1", 2, "bandstop", [8.0, 12.0], 100.0, 0.5, None),
    ("cheby1", 5, "bandstop", [1.0, 80.0], 200.0, 1.0, None),   # wide
    ("cheby1", 1, "bandstop", [95.0, 105.0], 1000.0, 3.0, None),  # narrow
    ("cheby1", 4, "bandstop", [0.5, 4.4], 10.0, 0.1, None),
    # --- cheby2 --------------------------------------------------------
    ("cheby2", 1, "lowpass", [5.0], 50.0, None, 20.0),
    ("cheby2", 4, "lowpass", [45.0], 100.0, None, 40.0),        # 0.45 fs
    ("cheby2", 7, "lowpass", [1.0], 200.0, None, 60.0),         # odd order 7
    ("cheby2", 8, "lowpass", [3.0], 1000.0, None, 80.0),
    ("cheby2", 2, "highpass", [0.5], 100.0, None, 30.0),
    ("cheby2", 5, "highpass", [180.0], 400.0, None, 50.0),      # 0.45 fs
    ("cheby2", 3, "highpass", [0.02], 10.0, None, 80.0),        # near DC
    ("cheby2", 6, "highpass", [10.0], 40.0, None, 25.0),
    ("cheby2", 2, "bandpass", [10.0, 20.0], 100.0, None, 40.0),
    ("cheby2", 4, "bandpass", [0.5, 5.0], 200.0, None, 60.0),
    ("cheby2", 5, "bandpass", [100.0, 110.0], 1000.0, None, 20.0),  # narrow
    ("cheby2", 3, "bandpass", [0.2, 4.5], 10.0, None, 80.0),    # wide, to 0.45 fs
    ("cheby2", 2, "bandstop", [45.0, 55.0], 200.0, None, 40.0),
    ("cheby2", 4, "bandstop", [10.0, 30.0], 100.0, None, 50.0),
    ("cheby2", 6, "bandstop", [5.0, 150.0], 400.0, None, 70.0),  # wide
    ("cheby2", 1, "bandstop", [2.0, 4.0], 20.0, None, 20.0),
]

TWO_PI = 2.0 * math.pi
ANALOG = [
    # the paper's three filters, analog form
    ("cheby1", 2, "highpass", [TWO_PI * 0.5], 0.5, None),
    ("cheby1", 2, "lowpass", [TWO_PI * 5.0], 0.5, None),
    ("cheby1", 2, "bandpass", [TWO_PI * 0.5, TWO_PI * 5.0], 0.5, None),
    ("butter", 1, "lowpass", [1.0], None, None),
    ("butter", 5, "lowpass", [TWO_PI * 10.0], None, None),
    ("butter", 3, "highpass", [TWO_PI * 0.5], None, None),
    ("butter", 4, "bandpass", [TWO_PI * 1.0, TWO_PI * 2.0], None, None),
    ("butter", 2, "bandstop", [TWO_PI * 49.0, TWO_PI * 51.0], None, None),
    ("cheby1", 6, "lowpass", [TWO_PI * 2.0], 1.0, None),
    ("cheby1", 1, "highpass", [3.0], 3.0, None),
    ("cheby1", 3, "bandstop", [TWO_PI * 0.5, TWO_PI * 5.0], 0.1, None),
    ("cheby2", 3, "lowpass", [TWO_PI * 5.0], None, 40.0),
    ("cheby2", 4, "highpass", [TWO_PI * 0.5], None, 60.0),
    ("cheby2", 5, "bandpass", [TWO_PI * 0.5, TWO_PI * 5.0], None, 30.0),
    ("cheby2", 2, "bandstop", [TWO_PI * 10.0, TWO_PI * 20.0], None, 50.0),
    ("cheby2", 1, "lowpass", [100.0], None, 20.0),
    ("butter", 6, "bandstop", [TWO_PI * 0.1, TWO_PI * 100.0], None, None),
    ("cheby1", 4, "bandpass", [TWO_PI * 10.0, TWO_PI * 11.0], 2.0, None),
]

# Designs (by name) used for the filtering vectors.  Names are checked to exist.
FILTERING = [
    "cheby1-hp-2-rp0.5-0.5hz-fs200",          # paper
    "cheby1-lp-2-rp0.5-5hz-fs200",            # paper
    "cheby1-bp-2-rp0.5-0.5-5hz-fs200",        # paper
    "cheby2-bs-2-rs40-45-55hz-fs200",         # cheby2 bandstop
    "butter-bp-8-0.5-5hz-fs200",              # order-8 butter bandpass
    "butter-lp-1-10hz-fs100",                 # order 1
    "butter-lp-7-20hz-fs200",                 # order-7 (odd) lowpass
    "cheby2-lp-7-rs60-1hz-fs200",             # odd cheby2 lowpass
    "butter-hp-5-2hz-fs200",
    "cheby1-bs-5-rp1-1-80hz-fs200",
    "cheby2-bp-4-rs60-0.5-5hz-fs200",
    "cheby1-hp-4-rp2-45hz-fs100",             # cutoff 0.45 fs
]

BT_SHORT = {"lowpass": "lp", "highpass": "hp", "bandpass": "bp", "bandstop": "bs"}


def fmt_num(v: float) -> str:
    """Short stable text for a number in a design name."""
    return f"{v:g}"


def design_name(fam, n, bt, fc, fs, rp, rs, analog=False):
    parts = [fam, BT_SHORT[bt], str(n)]
    if rp is not None:
        parts.append("rp" + fmt_num(rp))
    if rs is not None:
        parts.append("rs" + fmt_num(rs))
    if analog:
        parts.append("-".join(f"{f:.6g}" for f in fc) + "radps")
    else:
        parts.append("-".join(fmt_num(f) for f in fc) + "hz")
        parts.append("fs" + fmt_num(fs))
    return "-".join(parts)


def call_design(fam, n, bt, fc, rp, rs, **kw):
    wn = fc[0] if len(fc) == 1 else list(fc)
    if fam == "butter":
        return sig.butter(n, wn, btype=bt, **kw)
    if fam == "cheby1":
        return sig.cheby1(n, rp, wn, btype=bt, **kw)
    if fam == "cheby2":
        return sig.cheby2(n, rs, wn, btype=bt, **kw)
    raise ValueError(fam)


def flist(a) -> list:
    """numpy array -> list of Python floats (exact repr in JSON)."""
    return [float(v) for v in np.asarray(a, dtype=float).ravel()]


def assert_no_warning(fn, *args, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn(*args, **kw)
    if caught:
        raise AssertionError(f"{fn.__name__} warned: {[str(w.message) for w in caught]}")
    return out


def pow2_scale(b: np.ndarray) -> np.ndarray:
    """Scale by an exact power of two so max|b| is in [0.5, 1).

    group_delay's 'near singular' test is an *absolute* threshold
    (|den| < 10*2e-16), which sections with tiny numerators (high-order, near-DC
    designs: b ~ 1e-12) trip everywhere although nothing is singular.  Group delay
    is gain-invariant and a power-of-two scale is exact in floating point, so the
    result is bit-identical to the unscaled call (checked below when that call does
    not warn).
    """
    m = np.max(np.abs(b))
    e = math.frexp(m)[1]
    return np.ldexp(b, -e)


def digital_grid(fs, fc, zeros):
    grid = np.geomspace(fs / 5000.0, 0.49 * fs, 40)
    grid = np.unique(np.concatenate([grid, np.asarray(fc, dtype=float)]))
    # zeros on the unit circle -> frequencies where the group delay is singular
    zf = []
    for z in zeros:
        if abs(abs(z) - 1.0) < 1e-9:
            zf.append(abs(np.angle(z)) * fs / TWO_PI)
    dropped = []
    keep = np.ones(grid.shape, dtype=bool)
    for f0 in zf:
        if f0 <= 0.0:
            continue  # zero at DC; grid starts at fs/5000 > 0
        near = np.abs(grid - f0) <= 1e-6 * f0
        if np.any(near):
            dropped.extend(float(g) for g in grid[near])
        keep &= ~near
    return grid[keep], dropped


def design_record(name, fam, n, bt, cutoff, rp, rs):
    """The keys that name a design, in the records' order; `cutoff` its edge keys."""
    return {
        "name": name,
        "family": fam,
        "order": n,
        "btype": bt,
        **cutoff,
        "ripple_db": None if rp is None else float(rp),
        "stopband_db": None if rs is None else float(rs),
    }


def zpk_record(z, p, k):
    """Zeros, poles (real and imaginary parts) and gain as record keys."""
    return {
        "z_re": flist(np.real(z)), "z_im": flist(np.imag(z)),
        "p_re": flist(np.real(p)), "p_im": flist(np.imag(p)),
        "k": float(k),
    }


def make_digital(spec):
    fam, n, bt, fc, fs, rp, rs = spec
    name = design_name(fam, n, bt, fc, fs, rp, rs)
    sos = assert_no_warning(call_design, fam, n, bt, fc, rp, rs, fs=fs, output="sos")
    z, p, k = assert_no_warning(call_design, fam, n, bt, fc, rp, rs, fs=fs, output="zpk")
    grid, dropped = digital_grid(fs, fc, z)
    w, h = assert_no_warning(sig.sosfreqz, sos, worN=grid, fs=fs)
    # scipy returns w round-tripped through 2*pi*f/fs: may differ from the input by 1 ulp.
    # freq_hz stores the grid that was passed in.
    assert np.allclose(w, grid, rtol=1e-15, atol=0), name
    gd = np.zeros_like(grid)
    for sec in sos:
        b_s, a_s = sec[:3], sec[3:]
        _, g = assert_no_warning(sig.group_delay, (pow2_scale(b_s), a_s), w=grid, fs=fs)
        # same call unscaled: if it does not warn, it must be bit-identical
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _, g_raw = sig.group_delay((b_s, a_s), w=grid, fs=fs)
        if not caught:
            assert np.array_equal(g, g_raw), name
        else:
            STATS["gd_spurious_near_singular"].add(name)
        gd += g
    if dropped:
        STATS["grid_points_dropped"][name] = dropped
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(gd)), name
    cutoff = {"cutoff_hz": [float(f) for f in fc], "fs_hz": float(fs)}
    return {
        **design_record(name, fam, n, bt, cutoff, rp, rs),
        "sos": [flist(row) for row in sos],
        **zpk_record(z, p, k),
        "freq_hz": flist(grid),
        "h_re": flist(h.real), "h_im": flist(h.imag),
        "gd_samples": flist(gd),
        "gd_exact_samples": gd_exact(sos, grid, fs),
    }


def gd_exact(sos, grid, fs):
    """Group delay of the float64 sections evaluated in 40-digit arithmetic (mpmath).

    scipy's group_delay convolves b with reversed a and loses up to ~1e-5 of its value
    where a high-pass section nearly cancels near DC; this is the reference that the
    Rust side is held to at 1e-9.  Formula per polynomial c: Re(sum n c_n z^-n / sum c_n z^-n).
    """
    import mpmath as mp

    mp.mp.dps = 40
    out = []
    for f in grid:
        zm1 = mp.exp(-1j * 2 * mp.pi * mp.mpf(float(f)) / mp.mpf(float(fs)))
        total = mp.mpf(0)
        for sec in sos:
            for c, sign in ((sec[:3], 1), (sec[3:], -1)):
                c = [mp.mpf(float(v)) for v in c]
                poly = c[0] + c[1] * zm1 + c[2] * zm1 ** 2
                dpoly = c[1] * zm1 + 2 * c[2] * zm1 ** 2
                total += sign * mp.re(dpoly / poly)
        out.append(float(total))
    return out


def make_analog(spec):
    fam, n, bt, wc, rp, rs = spec
    name = design_name(fam, n, bt, wc, None, rp, rs, analog=True)
    z, p, k = assert_no_warning(call_design, fam, n, bt, wc, rp, rs, analog=True, output="zpk")
    w = np.geomspace(0.01 * min(wc), 100.0 * max(wc), 40)
    ww, h = assert_no_warning(sig.freqs_zpk, z, p, k, worN=w)
    assert np.array_equal(ww, w), name
    assert np.all(np.isfinite(h)), name
    cutoff = {"cutoff_radps": [float(x) for x in wc]}
    return {
        **design_record(name, fam, n, bt, cutoff, rp, rs),
        **zpk_record(z, p, k),
        "w_radps": flist(w),
        "h_re": flist(h.real), "h_im": flist(h.imag),
    }


def dump_records(path: Path, header: dict, lists: dict):
    """JSON with one record per line (diff-friendly, compact). Floats via repr."""
    lines = ["{"]
    items = [f"{json.dumps(k)}: {json.dumps(v, allow_nan=False)}" for k, v in header.items()]
    for key, recs in lists.items():
        body = ",\n".join("  " + json.dumps(r, allow_nan=False) for r in recs)
        items.append(f"{json.dumps(key)}: [\n{body}\n ]")
    lines.append(",\n".join(" " + it if not it.startswith(" ") else it for it in items))
    lines.append("}")
    text = "\n".join(lines) + "\n"
    json.loads(text)  # self-check
    path.write_text(text)


def write_f64(path: Path, a: np.ndarray):
    a = np.ascontiguousarray(a, dtype="<f8")
    assert a.ndim == 1 and np.all(np.isfinite(a)), path
    path.write_bytes(a.tobytes())


def make_signal(n=12000, fs=200.0):
    rng = np.random.default_rng(SEED)
    t = np.arange(n) / fs
    x = (1.5 * np.sin(TWO_PI * 0.3 * t)
         + 0.8 * np.sin(TWO_PI * 2.1 * t + 0.4)
         + 0.3 * np.sin(TWO_PI * 11.0 * t)
         + 0.2 * rng.standard_normal(n)
         + 0.05 * t)
    return x


STATS = {"gd_spurious_near_singular": set(), "grid_points_dropped": {}, "notes": []}


def main() -> int:
    versions = {"scipy_version": scipy.__version__, "numpy_version": np.__version__}

    # ---- 1. designs ------------------------------------------------------
    digital = [make_digital(s) for s in DIGITAL]
    analog = [make_analog(s) for s in ANALOG]
    names = [d["name"] for d in digital]
    assert len(set(names)) == len(names), "duplicate digital names"
    anames = [d["name"] for d in analog]
    assert len(set(anames)) == len(anames), "duplicate analog names"
    dump_records(OUT / "dsp_designs.json", versions, {"digital": digital, "analog": analog})

    # ---- 2. filtering ----------------------------------------------------
    n, fs = 12000, 200.0
    x = make_signal(n, fs)
    write_f64(OUT / "signal_x.f64", x)
    by_name = {d["name"]: d for d in digital}
    cases = []
    for name in FILTERING:
        d = by_name[name]  # KeyError = typo in FILTERING
        sos = np.array(d["sos"])
        y1 = assert_no_warning(sig.sosfilt, sos, x)
        y2 = assert_no_warning(sig.sosfiltfilt, sos, x)
        n_sec = sos.shape[0]
        ntaps = 2 * n_sec + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
        padlen = 3 * ntaps
        # cross-check padlen: explicit padlen must reproduce the default exactly
        assert np.array_equal(sig.sosfiltfilt(sos, x, padlen=padlen), y2), name
        f1, f2 = f"sosfilt_{name}.f64", f"sosfiltfilt_{name}.f64"
        write_f64(OUT / f1, y1)
        write_f64(OUT / f2, y2)
        cases.append({
            "design": name,
            "sos": d["sos"],
            "zi": [flist(r) for r in sig.sosfilt_zi(sos)],
            "sosfilt": f1,
            "sosfiltfilt": f2,
            "padlen": padlen,
        })
    filt = {"signal": "signal_x.f64", "n": n, "fs_hz": fs,
            "padtype": "odd", "dtype": "float64 little-endian, raw, no header",
            "cases": cases}
    (OUT / "dsp_filtering.json").write_text(json.dumps(filt, allow_nan=False, indent=1) + "\n")

    # ---- 3. welch --------------------------------------------------------
    wcases = []
    for n_used in (5000, 12000):
        for fs_w in (1.0, 200.0):
            for nps in (None, 64, 100, 255, 1024):
                f, pxx = assert_no_warning(sig.welch, x[:n_used], fs=fs_w, nperseg=nps)
                eff = 256 if nps is None else nps
                wcases.append({"n": n_used, "fs_hz": fs_w, "nperseg": nps,
                               "nperseg_effective": eff, "noverlap": eff // 2,
                               "warning": None,
                               "freq_hz": flist(f), "psd": flist(pxx)})
    # len(x) < 256 with default nperseg: scipy warns and uses nperseg = len(x)
    for fs_w in (1.0, 200.0):
        n_used = 200
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            f, pxx = sig.welch(x[:n_used], fs=fs_w)
        msgs = [str(w.message) for w in caught]
        assert len(msgs) == 1 and "greater than" in msgs[0], msgs
        f2_, p2_ = assert_no_warning(sig.welch, x[:n_used], fs=fs_w, nperseg=n_used)
        assert np.array_equal(f, f2_) and np.array_equal(pxx, p2_)
        wcases.append({"n": n_used, "fs_hz": fs_w, "nperseg": None,
                       "nperseg_effective": n_used, "noverlap": n_used // 2,
                       "warning": msgs[0],
                       "freq_hz": flist(f), "psd": flist(pxx)})
    welch = dict(versions)
    welch.update({"signal": "signal_x.f64 (first n samples)",
                  "defaults": {"window": "hann (periodic, get_window default fftbins=True)",
                               "noverlap": "nperseg // 2", "nfft": "nperseg",
                               "detrend": "constant", "return_onesided": True,
                               "scaling": "density", "average": "mean"},
                  "cases": wcases})
    dump_records(OUT / "dsp_welch.json", {k: v for k, v in welch.items() if k != "cases"},
                 {"cases": wcases})

    # ---- summary -----------------------------------------------------------
    total_bin = sum(p.stat().st_size for p in OUT.glob("*.f64"))
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    print(f"digital designs: {len(digital)}, analog designs: {len(analog)}")
    print(f"filtering cases: {len(cases)}, welch cases: {len(wcases)}")
    print(f"binaries: {len(list(OUT.glob('*.f64')))} files, {total_bin} bytes")
    if STATS["grid_points_dropped"]:
        print("grid points dropped (zero on the unit circle):")
        for k, v in STATS["grid_points_dropped"].items():
            print(f"  {k}: {v}")
    if STATS["gd_spurious_near_singular"]:
        print("designs where unscaled group_delay warns 'near singular' (b rescaled by 2^k):")
        for k in sorted(STATS["gd_spurious_near_singular"]):
            print(f"  {k}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
