"""A parameter study from Python: σ of the car-body acceleration and of the wheel-1 – rail
force against speed, 60–300 km/h, for two track loss angles — a sweep of the crate (every case
its σ by Filon quadrature, the GIL released, Ctrl-C stops it) and NumPy for the rest.

    python python/examples/speed_study.py [OUT.png]
"""

import sys

import numpy as np

import railvib


def main(out="speed_study.png"):
    speeds_kmh = np.arange(60.0, 301.0, 20.0)
    loss_angles = np.array([0.1, 0.3])
    table = railvib.sweep(
        railvib.Scenario.paper(),
        {"track.loss_angle": loss_angles, "excitation.speed_kmh": speeds_kmh},
        progress=lambda done, total: print("\r%d/%d cases" % (done, total), end="", flush=True),
    )
    print()
    c = table.columns
    body = c["car_body_acceleration_m_s2"].reshape(len(loss_angles), len(speeds_kmh))
    force = c["wheel1_force_n"].reshape(len(loss_angles), len(speeds_kmh))
    # NumPy on the results: where σ grows fastest with speed, per loss angle
    slope = np.gradient(force, speeds_kmh, axis=1)
    for nu, s, b in zip(loss_angles, slope, body):
        print("nu = %.1f: car body sigma %.4f-%.4f m/s^2; wheel force sigma grows fastest at %.0f km/h (%.1f N per km/h)"
              % (nu, b.min(), b.max(), speeds_kmh[np.argmax(s)], s.max()))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: the figure is not drawn (pip install matplotlib)")
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for nu, yb, yf in zip(loss_angles, body, force):
        a.plot(speeds_kmh, yb, "o-", label="ν = %.1f" % nu)
        b.plot(speeds_kmh, yf / 1e3, "o-", label="ν = %.1f" % nu)
    a.set(xlabel="speed, km/h", ylabel="σ car-body acceleration, m/s²")
    b.set(xlabel="speed, km/h", ylabel="σ wheel-1 force, kN")
    a.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(*sys.argv[1:2])
