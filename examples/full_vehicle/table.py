"""A markdown table of a full-car scenario's cases against its "Passive" case.

    netsus simulate examples/full_vehicle/receiver_fast.toml --out DIR --json > run.json
    python examples/full_vehicle/table.py run.json [--limit 12.759]

Columns: the Wk RMS improvement of the corner accelerometers (the root mean square over the four corners)
and of the CG heave, the We-weighted pitch and roll RMS, the RMS travel and the RMS dynamic tyre load (over
the four corners) as multiples of passive, the largest travel [mm], the least tyre load [N], lift-offs and
the transmission rate. ``--limit`` (a percentage, e.g. the quarter car's random-delay limit of
``netsus bound``) adds the corner improvement's share of it; the limit is the quarter car's, so on the full
car the share is for orientation only.
"""
import argparse
import json


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="the JSON printed by `netsus simulate ... --json`")
    ap.add_argument("--limit", type=float, default=None, help="a Wk improvement limit [%%] to share against")
    a = ap.parse_args()
    m = json.load(open(a.run))["metrics"]
    if "Passive" not in m:
        raise SystemExit("the scenario needs a case named 'Passive' to compare against")
    p = m["Passive"]
    head = ["case", "corner Wk", "heave Wk", "pitch We x pas.", "roll We x pas.", "RMS travel x pas.",
            "RMS tyre load x pas.", "max travel [mm]", "min tyre load [N]", "lift-off", "rate"]
    if a.limit:
        head.insert(2, "share of limit")
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for name, r in m.items():
        corner = 100.0 * (1.0 - r["corner_wk_rms_m_s2"] / p["corner_wk_rms_m_s2"])
        row = [name, f"{corner:+.2f} %", f"{100.0 * (1.0 - r['heave_wk_rms_m_s2'] / p['heave_wk_rms_m_s2']):+.2f} %",
               f"{r['pitch_we_rms_rad_s2'] / p['pitch_we_rms_rad_s2']:.3f}",
               f"{r['roll_we_rms_rad_s2'] / p['roll_we_rms_rad_s2']:.3f}",
               f"{r['rms_deflection_m'] / p['rms_deflection_m']:.3f}", f"{r['dtl_ratio_rms'] / p['dtl_ratio_rms']:.3f}",
               f"{1e3 * r['max_deflection_m']:.1f}", f"{r['min_tyre_load_N']:.0f}", str(r["liftoff_events"]),
               f"{r['transmission_rate']:.2f}"]
        if a.limit:
            row.insert(2, f"{100.0 * corner / a.limit:.1f} %")
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
