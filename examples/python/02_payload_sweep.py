"""A payload sweep: the position RSME of each controller as the tool's mass m4 grows.

Two sweeps of the four built-in laws (cpmsim.sweep, the study of `cpmsim sweep`, on all cores):
robot.m4 sets the robot of the controller's model and of the plant (a payload the controller
knows); plant.m4 sets the simulated robot's alone (a payload it does not know, the law designed
on the paper's 0.3 kg). A Python law, PD + gravity computed on the nominal robot (slow, one
Python call per evaluation, but exact), checks the second sweep's pd_gravity.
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
    # No gains in the base: each law takes Table 3's.
    base = cpmsim.Scenario().set("simulation.duration", args.duration)
    results: dict[str, list[float]] = {}
    for key, case in [("robot.m4", "known payload"), ("plant.m4", "unknown payload")]:
        doc = cpmsim.sweep(base, set={"controller.type": list(cpmsim.CONTROLLERS), key: masses})
        for row in doc["results"]:  # controller.type varies fastest, then the mass
            results.setdefault(f"{row['values']['controller.type']} ({case})", []).append(row["position_rsme"])
    python_law = []
    for m4 in masses:
        s = cpmsim.paper_scenario("pd_gravity").set("robot.m4", m4).set("simulation.duration", args.duration)
        python_law.append(cpmsim.simulate(s, controller=nominal_pd_gravity(8507.0, 436.0)).metrics["position_rsme"])
    (out / "payload_sweep.json").write_text(json.dumps({"m4": masses, "position_rsme": results}, indent=2) + "\n")

    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for name, rsme in results.items():  # one colour per law; dashed: the payload it does not know
        colour = f"C{cpmsim.CONTROLLERS.index(name.split()[0])}"
        ax.semilogy(masses, rsme, "o--" if "unknown" in name else "o-", color=colour, lw=1, label=name)
    ax.set(xlabel="tool mass m4 [kg]", ylabel="position RSME [m]",
           title=f"Payload sweep, the paper's circle ({args.duration:g} s)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "payload_sweep.png", dpi=90)
    for name, rsme in results.items():
        print(f"{name:<40} " + " ".join(f"{v:.3e}" for v in rsme))
    print(f"{'pd_gravity (Python law, nominal model)':<40} " + " ".join(f"{v:.3e}" for v in python_law))
    # The Python law on the nominal model is the built-in PD + gravity on a plant of that mass.
    unknown = results["pd_gravity (unknown payload)"]
    assert all(abs(p - b) <= 1e-9 * b for p, b in zip(python_law, unknown)), (python_law, unknown)
    # A payload the law does not know costs accuracy.
    assert unknown[-1] > results["pd_gravity (known payload)"][-1]
    print(f"wrote {out}/payload_sweep.json, payload_sweep.png")


if __name__ == "__main__":
    main()
