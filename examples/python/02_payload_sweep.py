"""A payload sweep: the position RSME of each controller as the tool's mass m4 grows.

Two cases for each mass: the built-in laws designed on the heavier robot itself (scenario key
robot.m4 sets both the plant and the controller's model: a payload the controller knows), and
a Python law, PD + gravity compensation computed on the paper's nominal 0.3 kg robot (a payload
it does not know; slow, one Python call per evaluation, but exact).
Writes payload_sweep.json and payload_sweep.png into --out.
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/02_payload_sweep.py --out out/
"""
import argparse
import json
import pathlib

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cpmsim  # noqa: E402


def nominal_pd_gravity(kp, kd):
    """PD + gravity compensation computed on the nominal robot (it does not know the payload)."""
    nominal = cpmsim.Model()

    def law(t, q, qd, q_d, qd_d, qdd_d):
        _, _, K = cpmsim.dynamics_terms(nominal, q_d, np.zeros(3))
        return kp * (q_d - q) + kd * (qd_d - qd) + K

    return law


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder of the outputs")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time of each run [s]")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    masses = [0.3, 0.8, 1.3, 2.0, 3.0]
    results = {c: [] for c in cpmsim.CONTROLLERS}
    results["pd_gravity (nominal model, Python law)"] = []
    for m4 in masses:
        for c in cpmsim.CONTROLLERS:
            s = cpmsim.paper_scenario(c).set("robot.m4", m4).set("simulation.duration", args.duration)
            results[c].append(cpmsim.simulate(s).metrics["position_rsme"])
        s = cpmsim.paper_scenario("pd_gravity").set("robot.m4", m4).set("simulation.duration", args.duration)
        r = cpmsim.simulate(s, controller=nominal_pd_gravity(8507.0, 436.0))
        results["pd_gravity (nominal model, Python law)"].append(r.metrics["position_rsme"])
    (out / "payload_sweep.json").write_text(json.dumps({"m4": masses, "position_rsme": results}, indent=2) + "\n")

    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for name, rsme in results.items():
        ax.semilogy(masses, rsme, "o-", lw=1, label=name)
    ax.set(xlabel="tool mass m4 [kg]", ylabel="position RSME [m]",
           title=f"Payload sweep, the paper's circle ({args.duration:g} s)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "payload_sweep.png", dpi=90)
    for name, rsme in results.items():
        print(f"{name:<40} " + " ".join(f"{v:.3e}" for v in rsme))
    # At the nominal mass the Python law on the nominal model is the built-in PD + gravity.
    assert abs(results["pd_gravity (nominal model, Python law)"][0] - results["pd_gravity"][0]) < 1e-9
    # A payload the law does not know costs accuracy.
    assert results["pd_gravity (nominal model, Python law)"][-1] > results["pd_gravity"][-1]
    print(f"wrote {out}/payload_sweep.json, payload_sweep.png")


if __name__ == "__main__":
    main()
