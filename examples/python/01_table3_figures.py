"""Table 3 of the paper, reproduced from Python, and its figures drawn with matplotlib.

Writes into --out (default: the current folder): table3.json (the rows, as `cpmsim table3
--json` writes them under "results"), desired_path.png (Fig. 9: the circle), errors.png (the
position error of the four controllers, Fig. 11-22) and forces.png (the desired forces from
inverse dynamics, Fig. 10, and the applied forces of computed torque).
Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/01_table3_figures.py --out out/
"""
import argparse
import json
import pathlib

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cpmsim  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder of the outputs")
    out = pathlib.Path(parser.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)

    runs = cpmsim.run_table3()  # the four controllers, on threads, GIL released
    rows = [run.json for run in runs]
    (out / "table3.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(f"{'controller':<16} {'pos RSME':>11} {'paper':>11} {'ratio':>6}")
    for row in rows:
        print(f"{row['controller']:<16} {row['position_rsme']:11.4e} {row['paper_position_rsme']:11.4e} "
              f"{row['position_rsme'] / row['paper_position_rsme']:6.3f}")

    # Fig. 9: the desired path and the path of computed torque.
    ct = runs[3].trace
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot(ct["x_d"], ct["y_d"], "k--", lw=1, label="desired")
    ax.plot(ct["x"], ct["y"], lw=1, label="computed torque")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="Desired path (z = 0.3 m)", aspect="equal")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "desired_path.png", dpi=90)

    # Fig. 11-22, |e| of the four controllers on one log axis: the README's figure, drawn by
    # the five lines the README shows (with the runs above instead of a second run_table3()).
    plt.figure()
    for run in runs:
        plt.semilogy(run.trace["t"], np.linalg.norm(run.trace["e"], axis=1), label=run.json["controller"])
    plt.xlabel("t [s]"); plt.ylabel("|e| [m]"); plt.ylim(1e-12, 1e-1); plt.legend()  # noqa: E702
    plt.savefig(out / "errors.png", dpi=80)

    # Fig. 10: the desired forces by inverse dynamics along q_d, vectorised over the samples.
    model = cpmsim.Model()
    t = ct["t"]
    dt = t[1] - t[0]
    qdd_d = np.gradient(ct["qd_des"], dt, axis=0)  # the circle's acceleration (numerical)
    F_d = cpmsim.inverse_dynamics(model, ct["q_des"], ct["qd_des"], qdd_d)
    fig, axes = plt.subplots(1, 3, figsize=(10, 3), sharex=True)
    for i, name in enumerate("xyz"):
        axes[i].plot(t, F_d[:, i], "k--", lw=1, label="desired (inverse dynamics)")
        axes[i].plot(t, ct["F_" + name], lw=1, label="applied, computed torque")
        axes[i].set(xlabel="t [s]", ylabel=f"F_{name} [N]")
    axes[0].legend(fontsize=7)
    fig.suptitle("Actuator forces")
    fig.tight_layout()
    fig.savefig(out / "forces.png", dpi=90)
    for name in ("table3.json", "desired_path.png", "errors.png", "forces.png"):
        assert (out / name).stat().st_size > 0, name
    # The paper's order of the position RSMEs: PD worst, computed torque best.
    assert [r["position_rsme"] for r in rows] == sorted((r["position_rsme"] for r in rows), reverse=True)
    print(f"wrote {out}/table3.json, desired_path.png, errors.png, forces.png")


if __name__ == "__main__":
    main()
