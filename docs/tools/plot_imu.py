"""Plot the firmware filter's estimate against the optical reference for one BROAD trial.

    hexa-sim imu-eval --quat-out /tmp/quats shared/data/broad/07_undisturbed_fast_rotation_B.csv
    python3 docs/tools/plot_imu.py shared/data/broad/07_undisturbed_fast_rotation_B.csv /tmp/quats/07_undisturbed_fast_rotation_B.csv docs/imu-07.png

Data: BROAD (Laidig, Caruso, Cereatti, Seel, Data 6(7) 2021, doi:10.3390/data6070072), CC BY 4.0.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def euler_zyx(w, x, y, z):
    roll = math.degrees(math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))))
    yaw = math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    return roll, pitch, yaw


def main(trial, quats, out):
    ref, est, t = [], [], []
    with open(trial) as f_trial, open(quats) as f_est:
        for row, q in zip(csv.DictReader(f_trial), csv.DictReader(f_est)):
            if not row["opt_qw"]:
                continue
            t.append(float(row["t_s"]))
            ref.append(euler_zyx(*(float(row[k]) for k in ("opt_qw", "opt_qx", "opt_qy", "opt_qz"))))
            est.append(euler_zyx(*(float(q[k]) for k in ("qw", "qx", "qy", "qz"))))
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for k, name in enumerate(["roll (°)", "pitch (°)", "yaw (°)"]):
        axes[k].plot(t, [r[k] for r in ref], label="optical reference", linewidth=1.6)
        axes[k].plot(t, [e[k] for e in est], label="hexa inertial filter (flight default)", linewidth=0.9)
        axes[k].set_ylabel(name)
        axes[k].grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(trial.split("/")[-1] + " — sensor-to-ENU, ZYX angles")
    axes[2].set_xlabel("time (s)")
    fig.text(0.01, 0.005, "Data: BROAD, Laidig et al., Data 6(7) 2021, CC BY 4.0", fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    main(*sys.argv[1:4])
