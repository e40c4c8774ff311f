#!/usr/bin/env python3
"""Writes synthetic_mtp_running_3p5ms.csv beside this script: a SYNTHETIC toe (MTP) angle profile.

No public running data set with a measured MTP angle was found (the common OpenSim running data lock the
toe joint at 0), so the rig's toe reference is made up, from the qualitative MTP pattern in running:
small dorsiflexion at foot strike, slight plantarflexion during loading, dorsiflexion rising through
mid-stance to a peak of about 30 deg just before toe-off, a quick return to about 0 in early swing, and
a slow rise back towards the strike angle at the end of swing.

The curve is a sum of periodic Gaussian bumps (smooth to every order and exactly periodic, so the
profile closes at 100 % and suits a C2 spline), scaled so its continuous range is 31.7 deg: the MTP range
implied by the reference paper's 1.2725 deg tracking RMSE being 4.02 % of the joint range. Angles are
offset so mid-swing (70 %) is 0 deg. Contact is 1 at 0..34 % like the Fukuchi et al. (2017) right leg at
3.5 m/s (resources/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv), whose stance it is meant to pair with.

Python 3 standard library only. Deterministic: running it again gives the same bytes.
"""

import math
from pathlib import Path

# (centre, width sigma, weight), centre and sigma as fractions of the gait cycle; weights are relative
# (the curve is rescaled to TARGET_RANGE_DEG afterwards).
# The push-off bumps are as wide as the timing allows: the peak acceleration (about 330 rad/s^2 at a
# 0.70 s stride) stays near the real ankle's (about 290 rad/s^2 in the Fukuchi file), not far beyond it.
BUMPS = (
    (0.000, 0.045, 3.5),   # dorsiflexion at (forefoot) strike
    (0.100, 0.040, -3.4),  # slight plantarflexion while the forefoot is loaded
    (0.220, 0.065, 10.0),  # heel rise: the toes start to extend
    (0.320, 0.050, 22.0),  # push-off: peak extension just before toe-off (34-35 %)
)
TARGET_RANGE_DEG = 31.7
ZERO_AT = 0.70      # mid-swing, toe near neutral
LAST_CONTACT_PCT = 34
FINE_GRID = 20000   # points per cycle used to find the continuous range

OUT = Path(__file__).with_name("synthetic_mtp_running_3p5ms.csv")


def shape(phase: float) -> float:
    # Each bump wrapped onto the neighbouring cycles makes the sum exactly periodic (the tails beyond
    # +-2 cycles are below 1e-300).
    return sum(w * math.exp(-0.5 * ((phase - c + k) / s) ** 2) for c, s, w in BUMPS for k in range(-2, 3))


def main() -> None:
    fine = [shape(i / FINE_GRID) for i in range(FINE_GRID)]
    scale = TARGET_RANGE_DEG / (max(fine) - min(fine))
    base = shape(ZERO_AT)

    def mtp_deg(phase: float) -> float:
        return scale * (shape(phase) - base)

    lo = scale * (min(fine) - base)
    hi = scale * (max(fine) - base)
    lines = [
        "# SYNTHETIC PROFILE - not measured data. Toe (MTP) angle for one running gait cycle, made up to "
        "follow the qualitative MTP pattern in running.",
        "# MADE BY: resources/profiles/make_synthetic_mtp.py (python3, stdlib only; rerun to regenerate). "
        "Sum of periodic Gaussian bumps (centre %, sigma %, relative weight): "
        + "; ".join(f"{100 * c:g}/{100 * s:g}/{w:g}" for c, s, w in BUMPS)
        + f"; scaled to a continuous range of {TARGET_RANGE_DEG:g} deg, 0 deg at {100 * ZERO_AT:g} % of the cycle.",
        f"# RANGE: {TARGET_RANGE_DEG:g} deg = the MTP range implied by the reference paper's 1.2725 deg RMSE being "
        f"4.02 % of the joint range. Continuous min {lo:.2f} deg, max {hi:.2f} deg.",
        "# ANGLE: mtp_deg, degrees, + = toe extension (dorsiflexion). 101 points, 0-100 % of the cycle, "
        "foot strike at 0 %; the 100 % row repeats 0 % (closing row).",
        f"# CONTACT: 1 at 0..{LAST_CONTACT_PCT} %, as the right leg at 3.5 m/s of Fukuchi, Fukuchi & Duarte (2017), "
        "PeerJ 5:e3298, doi:10.7717/peerj.3298 (timing only; no MTP data come from that data set).",
        "# STRIDE: not in the file; load with stride=0.70 (see resources/profiles/README.md).",
        "pct_gait_cycle,mtp_deg,contact",
    ]
    for pct in range(101):
        contact = 1 if pct <= LAST_CONTACT_PCT else 0
        value = mtp_deg(pct / 100.0)
        lines.append(f"{pct},{value:.4f},{contact}".replace("-0.0000", "0.0000"))
    OUT.write_text("\n".join(lines) + "\n", encoding="ascii", newline="\n")


if __name__ == "__main__":
    main()
