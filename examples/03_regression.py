"""Regress a mixed run against the all-simplified run of the same scenario, connection by connection.

The reference paper found the two agree very well, with small differences at curve transitions; this prints
the connections that differ most, relative to their peak force, and whether that was on a transition.
Set LONGTRAIN_T_END (s) for a short run.
"""
import os

from cosim import regress

t_end = float(os.environ.get("LONGTRAIN_T_END", "600"))
wagon = os.environ.get("LONGTRAIN_WAGON", "detailed")
out = os.environ.get("LONGTRAIN_OUTPUT", "regression")

rows = regress("benchmark-curved", detailed=[2, 26], wagon=wagon, t_end=t_end, output_dir=out)
worst = sorted(rows, key=lambda r: -r["max_diff_over_peak"])[:5]
for r in worst:
    print(f"{r['label']:>12s}: max |dF| {r['max_abs_diff_kN']:7.2f} kN = {100 * r['max_diff_over_peak']:.3f} % of its peak, "
          f"at t = {r['t_max_diff_s']:.1f} s{' (curve transition)' if r['on_transition'] else ''}")
print(f"all connections: {out}/regression.csv")
