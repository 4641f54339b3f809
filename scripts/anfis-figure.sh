#!/usr/bin/env bash
# The figure and the numbers of docs/anfis.md: simulate the training run (test/anfis/train.toml),
# train the ANFIS feedforward with the defaults, evaluate it along the paper's circle, and run the
# circle under PD and anfis_pd on the same plant (a 1.3 kg tool, slider friction).
#   bash scripts/anfis-figure.sh [build/cpmsim] [docs/anfis.png]
# Needs Debian's python3 with numpy and matplotlib (/usr/bin/python3).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cli="${1:-$root/build/cpmsim}"
png="${2:-$root/docs/anfis.png}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$cli" simulate "$root/test/anfis/train.toml" --csv "$tmp/train.csv" > /dev/null
"$cli" train-anfis "$tmp/train.csv" -o "$tmp/model.json" --evaluate "$root/test/anfis/circle_pd.toml"
cp "$root/test/anfis/circle_anfis.toml" "$tmp/"
echo "--- anfis_pd on the circle:"
"$cli" simulate "$tmp/circle_anfis.toml" --csv "$tmp/anfis.csv" | grep -E "RSME|max"
echo "--- pd on the circle:"
"$cli" simulate "$root/test/anfis/circle_pd.toml" --csv "$tmp/pd.csv" | grep -E "RSME|max"
/usr/bin/python3 - "$tmp" "$png" <<'PY'
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d, png = sys.argv[1], sys.argv[2]
def load(name):
    a = np.genfromtxt(f"{d}/{name}.csv", delimiter=",", names=True)
    return a["t"], np.sqrt(a["e_x"]**2 + a["e_y"]**2 + a["e_z"]**2)
fig, ax = plt.subplots(figsize=(7, 3.2))
for name, label in (("pd", "PD (eq. 40, Table 3 gains)"), ("anfis", "anfis_pd (ANFIS feedforward + the same PD)")):
    t, e = load(name)
    ax.semilogy(t, 1e3 * np.maximum(e, 1e-9), label=label)
ax.set_ylim(1e-2, 10)
ax.axvline(0.3, color="grey", lw=0.8, ls=":")
ax.set_xlabel("t [s]")
ax.set_ylabel("|e| [mm]")
ax.set_title("Paper's circle, plant with a 1.3 kg tool and slider friction")
ax.grid(True, which="both", lw=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(png, dpi=110)
PY
echo "figure written to $png"
