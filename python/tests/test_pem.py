"""PEM (the crate) equals H* S Hᵀ computed in NumPy from the returned transfer matrices:
an independent implementation of eq. 3 with the wheelsets' time lags."""

import numpy as np

import railvib

SPEED = 100.0 / 3.6  # m/s


def lags_from_geometry(vehicle, speed):
    """t_j = d_j / V with d = [0, 2 l_t, 2 l_c, 2 l_c + 2 l_t] (wheelset 1 leads)."""
    lt, lc = vehicle["half_wheelbase"], vehicle["half_bogie_spacing"]
    return np.array([0.0, 2 * lt, 2 * lc, 2 * lc + 2 * lt]) / speed


def direct_auto_psd(h, s, omega, lags):
    """Diagonal of S_out = H* S_in Hᵀ, S_in[j, k] = S(ω) e^{iω(t_j − t_k)} (eqs 3, 4)."""
    phase = np.exp(1j * omega[None, None, :] * (lags[:, None, None] - lags[None, :, None]))
    s_in = s[None, None, :] * phase  # (4, 4, n)
    out = np.einsum("rjn,jkn,rkn->rn", h.conj(), s_in, h)
    # the scale of the terms summed, for the rounding tolerance
    scale = np.einsum("rjn,jkn,rkn->rn", np.abs(h), np.abs(s_in), np.abs(h))
    return out, scale


def test_pem_equals_direct_hsht_from_the_transfer():
    model = railvib.CoupledModel()
    spectrum = railvib.Spectrum("paper")
    f = np.geomspace(0.5, 1000.0, 400)
    omega = 2 * np.pi * f
    lags = lags_from_geometry(railvib.VehicleParams(), SPEED)
    assert np.allclose(model.lags(SPEED), lags, rtol=1e-15, atol=0)
    h = model.transfer(omega)
    s = spectrum.temporal(omega, SPEED)
    out, scale = direct_auto_psd(h, s, omega, lags)
    # imaginary parts of the diagonal are rounding only
    assert np.all(np.abs(out.imag) <= 1e-12 * scale)
    rows = list(railvib.TRANSFER_ROWS)
    expected = {
        "car_body_acceleration": (out.real[rows.index("car_body_bounce")] * omega**4,
                                  scale[rows.index("car_body_bounce")] * omega**4),
        "bogie1_acceleration": (out.real[rows.index("bogie1_bounce")] * omega**4,
                                scale[rows.index("bogie1_bounce")] * omega**4),
        "wheel1_force": (out.real[rows.index("wheelset1_force")] / 4,  # per wheel: half the force
                         scale[rows.index("wheelset1_force")] / 4),
        "rail4_displacement": (out.real[rows.index("rail4_displacement")],
                               scale[rows.index("rail4_displacement")]),
    }
    pem = model.psd(spectrum, SPEED, f, list(expected))
    assert np.array_equal(pem.omega, omega)
    for name, (direct, sc) in expected.items():
        got = pem.psd_per_rad_s[name]
        # PEM and the direct product differ by rounding: 1e-12 of the terms' scale (16 products
        # of four factors each, a few ulps apiece)
        assert np.all(np.abs(got - direct) <= 1e-12 * sc), name
        assert np.allclose(pem.psd_per_hz[name], 2 * np.pi * got, rtol=1e-15, atol=0)


def test_the_lag_sign_matters():
    # the comparison above can fail: the conjugate phase (the lags reversed) gives other PSDs
    model = railvib.CoupledModel()
    f = np.geomspace(0.5, 100.0, 200)
    omega = 2 * np.pi * f
    lags = lags_from_geometry(railvib.VehicleParams(), SPEED)
    h = model.transfer(omega)
    s = railvib.Spectrum("paper").temporal(omega, SPEED)
    right, _ = direct_auto_psd(h, s, omega, lags)
    wrong, _ = direct_auto_psd(h, s, omega, -lags)
    row = list(railvib.TRANSFER_ROWS).index("car_body_pitch")
    assert np.max(np.abs(right.real[row] - wrong.real[row]) / right.real[row]) > 1e-3


def test_pseudo_response_is_h_times_the_pseudo_excitation():
    model = railvib.CoupledModel()
    omega = 2 * np.pi * np.array([1.0, 7.0, 60.0, 400.0])
    lags = model.lags(SPEED)
    s = railvib.Spectrum("paper").temporal(omega, SPEED)
    pseudo = np.sqrt(s)[:, None] * np.exp(-1j * omega[:, None] * np.asarray(lags)[None, :])  # eq. 5
    y = model.pseudo_response(omega, pseudo)
    h = model.transfer(omega)
    hy = np.einsum("rjn,nj->rn", h, pseudo)
    scale = np.einsum("rjn,nj->rn", np.abs(h), np.abs(pseudo))
    assert y.shape == (18, 4) and y.dtype == np.complex128
    assert np.all(np.abs(y - hy) <= 1e-12 * scale)
    # one pseudo excitation of shape (4,) for every frequency
    y1 = model.pseudo_response(omega, pseudo[1])
    assert np.array_equal(y1[:, 1], y[:, 1])
