#!/usr/bin/env python3
"""Reference workflow: the LMI solves of the module proof table with cvxpy.

The proofs of `maglev_robust::proof` pose, for each attempt (box, decay
rate, split), one SDP on the midpoints of the interval enclosure
(crates/maglev-robust/src/proof/lmi.rs, `solve`). This script poses the same
LMIs, from the same data, in cvxpy and solves them with CLARABEL, as an
engineer scripting the proof in Python would. The data are written by the
Rust side:

    cargo bench -p maglev-robust --bench proof -- 330 --dump /tmp/lmis

It times only the solves (posing in cvxpy, its compilation and clarabel);
the equilibria, enclosures and the rigorous interval check of each
certificate are Rust-only and not included.

Not part of the test suite and not needed by the product. Run:
    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install cvxpy clarabel numpy
    /tmp/venv/bin/python bench/cvxpy_proof.py /tmp/lmis/lmis-330V.json [--json]
"""

import argparse
import json
import math
import time

import cvxpy as cp
import numpy as np

# crate::lmi::RELATIVE_MARGIN: a strict LMI F ≻ 0 is handed to the solver
# as F ≽ m I, m = RELATIVE_MARGIN × (‖F0‖, or the largest ‖F_k‖ when F0 = 0).
RELATIVE_MARGIN = 1e-7


def pose(d):
    """The LMIs of proof::lmi::solve for one solve's data `d`."""
    a, b, k = (np.array(d[x], dtype=float) for x in ("a", "b", "k"))
    n, nw = a.shape[0], len(d["u_room"])
    q = cp.Variable((n, n), symmetric=True)
    z = cp.Variable((nw, n))
    # Q ≻ 0: its terms E_ij + E_ji have Frobenius norm √2 at most.
    cons = [q >> RELATIVE_MARGIN * math.sqrt(2.0) * np.eye(n)]
    kq = k @ q
    for sigma in range(1 << nw):
        dh = np.diag([1.0 if sigma & (1 << i) else 0.0 for i in range(nw)])
        s = (np.eye(nw) - dh) @ kq + dh @ z
        aq = a @ q + b @ s
        top = aq + aq.T + 2.0 * d["lambda"] * q
        rows = []
        if d["deltas"]:
            mu = cp.Variable(len(d["deltas"]))
            for kk, delta in enumerate(d["deltas"]):
                dv = np.array(delta["d"]).reshape(n, 1)
                top = top + mu[kk] * (dv @ dv.T)
                if "state" in delta["f"]:
                    rows.append(np.array(delta["f"]["state"]).reshape(1, n) @ q)
                else:
                    j, p = delta["f"]["input"]
                    e = np.zeros((1, nw))
                    e[0, j] = p
                    rows.append(e @ s)
            fq = cp.vstack(rows)
            psi = cp.bmat([[top, fq.T], [fq, -cp.diag(mu)]])
        else:
            psi = top
        # Ψ ≼ −1e-6 I (an absolute margin).
        cons.append(-psi >> 1e-6 * np.eye(psi.shape[0]))
    for s_, h in enumerate(d["half"]):
        if h is not None:
            cons.append(q[s_, s_] <= h * h * (1.0 - 1e-6))
    for j in range(nw):
        room = d["u_room"][j] * (1.0 - 1e-6)
        zj = cp.reshape(z[j, :] / room, (1, n), order="C")
        block = cp.bmat([[np.ones((1, 1)), zj], [zj.T, q]])
        cons.append(block >> RELATIVE_MARGIN * np.eye(n + 1))
    t = cp.Variable()
    cons.append(t >= 0)
    for g, w in d["targets"]:
        g = np.array(g).reshape(n, 1)
        cons.append(cp.bmat([[cp.reshape(t * w * w, (1, 1), order="C"), g.T], [g, q]]) >> 0)
    return cp.Problem(cp.Minimize(t), cons), t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dump", help="lmis-<U>V.json written by the proof bench's --dump")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()
    with open(args.dump) as f:
        data = json.load(f)
    times, solver_times, statuses = [], [], {}
    for d in data:
        start = time.perf_counter()
        prob, t = pose(d)
        try:
            prob.solve(solver=cp.CLARABEL)
            status = prob.status
            solver_times.append(prob.solver_stats.solve_time or 0.0)
        except cp.error.SolverError:
            # clarabel stopped without a solution (as the Rust side reports
            # a solver error); the time spent still counts.
            status = "solver_error"
        times.append(time.perf_counter() - start)
        statuses[status] = statuses.get(status, 0) + 1
    out = {
        "solves": len(times),
        "total_s": sum(times),
        "per_solve_ms": 1e3 * sum(times) / max(len(times), 1),
        "clarabel_s": sum(solver_times),
        "statuses": statuses,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(
            f"{out['solves']} solves: {out['total_s']:.2f} s in all "
            f"({out['per_solve_ms']:.0f} ms each; clarabel's own solve time "
            f"{out['clarabel_s']:.2f} s); statuses {statuses}"
        )


if __name__ == "__main__":
    main()
