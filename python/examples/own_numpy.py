"""railvib's transfer matrices inside your own NumPy code: the cross-spectrum and coherence
between the car-body bounce and pitch accelerations and the wheel-1 and wheel-4 forces, which
the crate's runs do not report, from H(ω) and the lagged pseudo excitation (eqs 5, 6):
ỹ = H f̃ with f̃_j = e^{−iω t_j} √S̃(ω), S_xy = conj(ỹ_x) ỹ_y.

    python python/examples/own_numpy.py [OUT.png]
"""

import sys

import numpy as np

import railvib

TRAPZ = getattr(np, "trapezoid", None) or np.trapz  # NumPy 2 renamed it

SPEED = 160.0 / 3.6  # m/s


def main(out="own_numpy.png"):
    model = railvib.CoupledModel()
    f_hz = np.geomspace(0.5, 200.0, 1500)
    omega = 2 * np.pi * f_hz
    h = model.transfer(omega)  # (18, 4, n), per m of irregularity
    s = railvib.Spectrum("fra-5").temporal(omega, SPEED)  # m²/(rad/s)
    lags = np.asarray(model.lags(SPEED))
    pseudo = np.sqrt(s)[None, :] * np.exp(-1j * omega[None, :] * lags[:, None])  # (4, n)
    y = np.einsum("rjn,jn->rn", h, pseudo)
    rows = railvib.TRANSFER_ROWS
    bounce = -(omega**2) * y[rows.index("car_body_bounce")]  # accelerations: (iω)² ỹ
    pitch = -(omega**2) * y[rows.index("car_body_pitch")]
    f1 = 0.5 * y[rows.index("wheelset1_force")]  # per wheel
    f4 = 0.5 * y[rows.index("wheelset4_force")]

    def coherence(a, b):
        return np.abs(np.conj(a) * b) ** 2 / (np.abs(a) ** 2 * np.abs(b) ** 2)

    # one coherent source: the coherence of any two responses is 1 wherever both are non-zero;
    # what varies is the phase of the cross-spectrum
    phase_bp = np.angle(np.conj(bounce) * pitch)
    phase_f = np.angle(np.conj(f1) * f4)
    print("coherence bounce/pitch: min %.12f (one coherent source)" % coherence(bounce, pitch).min())
    sigma_body = np.sqrt(TRAPZ(np.abs(bounce) ** 2, omega))
    print("car-body sigma on this grid, NumPy: %.5f m/s^2" % sigma_body)
    print("railvib psd on the same grid:        %.5f m/s^2" % model.psd(
        railvib.Spectrum("fra-5"), SPEED, f_hz, ["car_body_acceleration"]).sigma["car_body_acceleration"])
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: the figure is not drawn (pip install matplotlib)")
        return
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a.semilogx(f_hz, np.degrees(phase_bp))
    a.set(ylabel="phase bounce→pitch, °")
    b.semilogx(f_hz, np.degrees(phase_f))
    b.set(xlabel="frequency, Hz", ylabel="phase wheel 1→4 force, °")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(*sys.argv[1:2])
