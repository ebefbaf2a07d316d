"""Thrust and efficiency of the paper's foil against St_TE, from Python.

    python examples/strouhal_scan.py

Three Strouhal numbers on coarse numerics (3 cycles of 64 steps). The founding paper's Fig. 3
trend, and linear theory's: thrust grows with St_TE and the efficiency falls. The script asserts
both, and prints a small table with units from the registry.
"""

from __future__ import annotations

import caudal

rows = []
for st_te in (0.2, 0.3, 0.4):
    result = caudal.run(st_te=st_te, cycles=3, steps_per_cycle=64, average_cycles=2)
    rows.append((st_te, float(result.C_T), float(result.efficiency), float(result.thrust)))

print(f"St_TE   C_T     efficiency   thrust [{caudal.unit('thrust')}]")
for st_te, c_t, eta, thrust in rows:
    print(f"{st_te:5.2f} {c_t:7.4f} {eta:10.3f} {thrust:12.3f}")

c_t = [r[1] for r in rows]
eta = [r[2] for r in rows]
assert c_t[0] < c_t[1] < c_t[2], "thrust grows with St_TE"
assert eta[0] > eta[1] > eta[2], "efficiency falls with St_TE"
