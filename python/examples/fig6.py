"""Fig. 6 of Lu et al. (2008) from Python: the PSDs of car-body and bogie-1 acceleration and
of the wheel-1 – rail force at 100 km/h, on the symplectic infinite track and on the paper's
verification (a finite clamped FEM track 20 m beyond the outer wheelsets), and their σ.

    python python/examples/fig6.py [OUT.png]

Every number is the crate's; matplotlib draws the figure (skipped, with a message, when it is
not installed — the computation and the printed σ do not need it).
"""

import sys

import numpy as np

import railvib

RESPONSES = ["car_body_acceleration", "bogie1_acceleration", "wheel1_force"]
TITLES = ["(a) car body, (m/s²)²/Hz", "(b) bogie 1, (m/s²)²/Hz", "(c) wheel 1 – rail force, N²/Hz"]


def main(out="fig6.png"):
    scenario = railvib.Scenario.paper()  # Tables 1, 2; 100 km/h; eq. 30; 0.5–1000 Hz
    f_hz = scenario.grid_hz()
    symplectic = scenario.model()
    fem = railvib.CoupledModel(track_model="fem", fem_margin=20.0)
    spectrum, speed = scenario.spectrum, scenario.speed
    curves = {
        "symplectic": symplectic.psd(spectrum, speed, f_hz, RESPONSES),
        "FEM, 20 m margin": fem.psd(spectrum, speed, f_hz, RESPONSES),
    }
    run = scenario.run()  # σ by Filon quadrature (converged), as `railvib run`
    print("sigma (Filon, symplectic): car body %.5f m/s^2, bogie 1 %.5f m/s^2, wheel 1 force %.1f N"
          % (run.sigma["car_body_acceleration_m_s2"], run.sigma["bogie1_acceleration_m_s2"],
             run.sigma["wheel1_force_n"]))
    for label, p in curves.items():
        print("sigma (trapezoid on the figure's grid, %s): %s" % (
            label, ", ".join("%s %.5g %s" % (r, p.sigma[r], p.units[r]) for r in RESPONSES)))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: the figure is not drawn (pip install matplotlib)")
        return
    fig, axes = plt.subplots(3, 1, figsize=(6, 9), sharex=True)
    for ax, r, title in zip(axes, RESPONSES, TITLES):
        for (label, p), style in zip(curves.items(), ["-", "--"]):
            ax.loglog(p.f_hz, p.psd_per_hz[r], style, label=label)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("frequency, Hz")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(*sys.argv[1:2])
