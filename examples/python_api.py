"""Run one case from Python, read its typed result and check the energy balance.

    python examples/python_api.py

The paper's foil at St_TE = 0.30, on coarse numerics (3 cycles of 96 steps; the metrics change
by well under 1 % from the default 6 x 256). Over a whole cycle the foil's kinetic energy
returns, so the work the two rigid actuators do per cycle, divided by the period, equals the mean
power delivered to the fluid (Eq. 4); the script asserts that balance.
"""

from __future__ import annotations

import caudal

result = caudal.run(st_te=0.30, cycles=3, steps_per_cycle=96, average_cycles=2)
print(f"C_T = {result.C_T:.4f}, C_P = {result.C_P:.4f}, efficiency = {result.efficiency:.3f}")
print(f"thrust = {result.thrust:.3f} {result.thrust.unit}, power = {result.power:.3f} "
      f"{result.power.unit}")

lateral, rotational = result.lateral, result.rotational
assert lateral is not None and rotational is not None
period = result.case.motion.period  # [s]
work = lateral.rigid.net_work + rotational.rigid.net_work  # [J/m] per cycle, last cycle
print(f"rigid actuators: {work / period:.4f} W/m against the fluid's {result.power:.4f} W/m")
# the balance holds to the cycle-to-cycle change of the loads (power averages 2 cycles)
assert abs(work / period - result.power) < 0.02 * result.power, "energy balance"

ds = result.timeseries  # xarray.Dataset, CF units
print(f"peak lateral force {float(abs(ds['Y']).max()):.3f} {ds['Y'].attrs['units']}")
print(f"optimum constant compliance, sway joint: {lateral.compliance_opt:.4g} "
      f"{caudal.unit('lateral.compliance_opt')}")
