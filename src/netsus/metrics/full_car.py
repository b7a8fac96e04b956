"""Metrics of a full-car result: CG heave / pitch / roll comfort, four corners' travel and tyre loads.

Per corner (``_FL`` .. ``_RR``): the largest and the RMS suspension travel, the RMS dynamic tyre load over
the static (``dtl_ratio_rms``), the least tyre load and lift-offs, the RMS force, the transmission rate and
the Wk-weighted RMS of the corner's own accelerometer (the signal a corner controller sees). The keys
without a corner combine the four: the largest travel, the least load, and for the RMS figures the root of
the mean of the corners' mean squares.

ISO 2631-1:1997 weightings: Wk for the vertical (heave) acceleration, We for
the rotational accelerations (pitch, roll), with the rotational axis
multiplying factors of the standard for a seated person's supporting
surface, k_rx = 0.63 m/rad (roll), k_ry = 0.40 m/rad (pitch), as widely
cited from the standard's comfort clause (not checked against its text
here). netsus applies them only in the ``*_equiv_m_s2`` keys, which express
a rotational weighted RMS as a translational one.
The body rotations are at the centre of gravity: no seat position is
modelled.
"""
from __future__ import annotations

import numpy as np

from ..vehicle.full_car import CORNERS
from .basic import peak, rms
from .comfort import weighted_signal
from .holding import deflection_stats, tyre_stats
from .network import transmission_stats

__all__ = ["summarise_full_car", "ROTATIONAL_FACTORS"]

ROTATIONAL_FACTORS = {"roll": 0.63, "pitch": 0.40}


def summarise_full_car(result, settle: float = 0.0) -> dict:
    """Flat dict of metrics (keys carry their units) for a :class:`~netsus.sim.full_car.FullCarResult`."""
    t = result.t
    fs = 1.0 / (t[1] - t[0])
    keep = t >= t[0] + settle
    out = {"duration_s": float(t[keep][-1] - t[keep][0]), "fs_Hz": fs}
    for name, sig, wname in (("heave", result.heave_acceleration, "Wk"),
                             ("pitch", result.pitch_acceleration, "We"),
                             ("roll", result.roll_acceleration, "We")):
        unit = "m_s2" if name == "heave" else "rad_s2"
        aw = weighted_signal(sig, fs, wname)[keep]
        out[f"{name}_rms_{unit}"] = rms(sig[keep])
        out[f"{name}_peak_{unit}"] = peak(sig[keep])
        out[f"{name}_{wname.lower()}_rms_{unit}"] = rms(aw)
        if name in ROTATIONAL_FACTORS:
            out[f"{name}_{wname.lower()}_equiv_m_s2"] = ROTATIONAL_FACTORS[name] * rms(aw)
    lift_total = 0
    for c, corner in enumerate(CORNERS):
        d = deflection_stats(result.suspension_deflection[keep, c], result.travel_limit)
        ty = tyre_stats(result.tyre_load[keep, c], float(result.static_tyre_load[c]), fs=fs)
        out[f"max_deflection_{corner}_m"] = d["max_abs_m"]
        out[f"rms_deflection_{corner}_m"] = d["rms_m"]
        out[f"dtl_ratio_rms_{corner}"] = ty["dtl_ratio_rms"]
        out[f"corner_wk_rms_{corner}_m_s2"] = rms(weighted_signal(result.corner_acceleration[:, c], fs, "Wk")[keep])
        out[f"deflection_limit_exceeded_{corner}"] = d["exceeded"]
        out[f"min_tyre_load_{corner}_N"] = ty["min_load_N"]
        out[f"liftoff_events_{corner}"] = int(ty["liftoff_events"])
        lift_total += int(ty["liftoff_events"])
        out[f"rms_force_{corner}_N"] = rms(result.force[keep, c])
        ts = transmission_stats(result.sent[c], result.sample_period)
        out[f"transmission_rate_{corner}"] = ts["transmission_rate"]
    out["max_deflection_m"] = float(np.max(np.abs(result.suspension_deflection[keep])))
    # over the four corners: the root of the mean of the corners' mean squares
    out["rms_deflection_m"] = float(np.sqrt(np.mean([out[f"rms_deflection_{c}_m"] ** 2 for c in CORNERS])))
    out["dtl_ratio_rms"] = float(np.sqrt(np.mean([out[f"dtl_ratio_rms_{c}"] ** 2 for c in CORNERS])))
    out["corner_wk_rms_m_s2"] = float(np.sqrt(np.mean([out[f"corner_wk_rms_{c}_m_s2"] ** 2 for c in CORNERS])))
    out["deflection_limit_exceeded"] = out["max_deflection_m"] > result.travel_limit
    out["min_tyre_load_N"] = float(np.min(result.tyre_load[keep]))
    out["liftoff_events"] = lift_total
    out["transmission_rate"] = float(np.mean(result.sent))
    # quarter-car-like keys so tables can show both vehicles
    out["rms_acceleration_m_s2"] = out["heave_rms_m_s2"]
    out["wk_rms_m_s2"] = out["heave_wk_rms_m_s2"]
    out["peak_acceleration_m_s2"] = out["heave_peak_m_s2"]
    out["rms_force_N"] = float(np.sqrt(np.mean(result.force[keep] ** 2)))
    return out
