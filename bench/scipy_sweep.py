#!/usr/bin/env python3
"""Reference workflow: the 16-mode reduced-model module sweep with scipy.

This is what a suspension engineer does today in MATLAB/Simulink or
scipy: integrate the reduced 8-state module ODE (docs/physics.md, "The
4-magnet module") under seed 001's weighted law U = L(R - alpha K' (X -
X_ref)), one run per actuator-failure mode, 1 s of simulated time each.
It mirrors crates/maglev-model/src/module.rs (force law, interpolated
gaps, penalty skids and rail, freewheel diodes) and the chopper clamp of
the shipped CMS-3 parameters, so the outcomes are comparable with
`maglev sweep`.

Not part of the test suite and not needed by the product. Run:
    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install numpy scipy
    /tmp/venv/bin/python bench/scipy_sweep.py [--repeat 3] [--json]
"""

import argparse
import json
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

G = 9.81
MU0 = 4e-7 * math.pi

# CMS-3 module, assets/params/cms3-module.toml
N, AREA, R = 324.0, 0.021, 0.5
MB, MC = 1000.0, 2000.0
D = 0.65
A0, I0 = 0.008, 26.0
SKID = 0.016
UDC, ALPHA = 330.0, 320.0

C = MU0 * N * N * AREA / 4.0
X = np.array([-1.5 * D, -0.5 * D, 0.5 * D, 1.5 * D])
ENDS = np.array([X[0], X[3]])
W = np.array([[1.0, 0.0], [2 / 3, 1 / 3], [1 / 3, 2 / 3], [0.0, 1.0]])
LENGTH = 4 * D
IB = MB * LENGTH**2 / 12.0
MOB = 1.0 / MB + np.outer(ENDS, X) / IB  # 2x4
MOB_ENDS = 1.0 / MB + np.outer(ENDS, ENDS) / IB  # 2x2

# contact.rs: ContactLaw::for_mass(MB + MC, SKID)
K_SKID = (MB + MC) * G / 2.0 / 1e-4
D_SKID = 2.0 * math.sqrt(K_SKID * (MB + MC) / 2.0)
K_RAIL, D_RAIL = 10.0 * K_SKID, 2.0 * D_SKID
FLOOR = 0.5e-3

K_PRIME = np.array([
    [-3117.3, 1258.2, -77.6, -19.3, 0.12, 0.0, 0.0, 0.0],
    [-3117.3, 1258.2, -77.6, -19.3, 0.0, 0.12, 0.0, 0.0],
    [1258.2, -3117.3, -19.3, -77.6, 0.0, 0.0, 0.12, 0.0],
    [1258.2, -3117.3, -19.3, -77.6, 0.0, 0.0, 0.0, 0.12],
])
X_REF = np.array([A0, A0, 0, 0, I0, I0, I0, I0])
BIAS = R * I0


def derivative(t, x, alive):
    c, cd, i = x[0:2], x[2:4], x[4:8]
    a = W @ c
    ad = W @ cd
    af = np.maximum(a, FLOOR)
    u = alive * np.clip(BIAS - ALPHA * (K_PRIME @ (x - X_REF)), -UDC, UDC)
    force = C * i * i / (af * af)
    down = -force
    pen = np.where(a < 0.0, np.maximum(K_RAIL * -a - D_RAIL * ad, 0.0), 0.0)
    down = down + pen
    depth = c - SKID
    skid = np.where(depth > 0.0, -np.maximum(K_SKID * depth + D_SKID * cd, 0.0), 0.0)
    springs = MC * G / 2.0 + skid
    acc = G + MOB @ down + MOB_ENDS @ springs
    ki = 2.0 * C * i / (af * af)
    ind = 2.0 * C / af
    di = (u - R * i + ki * ad) / ind
    di = np.where((i <= 0.0) & (di < 0.0), 0.0, di)
    return np.concatenate([cd, acc, di])


def run_mode(mode, duration=1.0):
    alive = np.array([0.0 if mode >> k & 1 else 1.0 for k in range(4)])
    sol = solve_ivp(derivative, (0.0, duration), X_REF.copy(), args=(alive,),
                    method="RK45", rtol=1e-6, atol=1e-9)
    gaps = sol.y[0:2]
    end = gaps[:, -1]
    if (W @ gaps).min() <= 0.0:
        outcome = "rail_strike"
    elif end.max() >= SKID:
        outcome = "landed"
    else:
        outcome = "levitated"
    return {
        "mode": mode,
        "outcome": outcome,
        "max_gap_deviation_mm": float(np.abs(gaps - A0).max() * 1e3),
        "evaluations": int(sol.nfev),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        rows = [run_mode(m) for m in range(16)]
        times.append(time.perf_counter() - start)
    median = sorted(times)[len(times) // 2]
    if args.json:
        print(json.dumps({"median_s": median, "times_s": times, "modes": rows}, indent=2))
        return
    for r in rows:
        print(f"mode {r['mode']:2d}: {r['outcome']:12s} max |gap - 8 mm| "
              f"{r['max_gap_deviation_mm']:.3f} mm ({r['evaluations']} evaluations)")
    print(f"16-mode sweep, 1 s each: median {median:.3f} s over {args.repeat} runs")


if __name__ == "__main__":
    main()
