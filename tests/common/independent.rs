//! Independent re-statements of the paper's models, written from its text (Tables 1–2,
//! Sections 2, 4.2, 5.1 and eq. 30) without calling railvib: the oracles of the tests.
#![allow(dead_code)]
// index loops mirror the matrices' formulas
#![allow(clippy::needless_range_loop)]

use railvib::vehicle::VehicleParams;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// The paper's data (Tables 1, 2), written out again here.
// ---------------------------------------------------------------------------------------------

pub struct Veh {
    pub mc: f64,
    pub jc: f64,
    pub mt: f64,
    pub jt: f64,
    pub mw: f64,
    pub kc: f64,
    pub cc: f64,
    pub kt: f64,
    pub ct: f64,
    pub lc: f64,
    pub lt: f64,
    pub g_contact: f64,
    pub gravity: f64,
}

impl Veh {
    pub fn from(p: &VehicleParams) -> Self {
        Veh {
            mc: p.car_body_mass,
            jc: p.car_body_pitch_inertia,
            mt: p.bogie_mass,
            jt: p.bogie_pitch_inertia,
            mw: p.wheelset_mass,
            kc: p.secondary_stiffness,
            cc: p.secondary_damping,
            kt: p.primary_stiffness,
            ct: p.primary_damping,
            lc: p.half_bogie_spacing,
            lt: p.half_wheelbase,
            g_contact: p.contact_constant,
            gravity: p.gravity,
        }
    }

    /// k_h = 3 P0^{1/3} / G, P0 = (M_c + 2 M_t + 4 M_w) g / 8 (Section 2).
    pub fn kh(&self) -> f64 {
        let p0 = (self.mc + 2.0 * self.mt + 4.0 * self.mw) * self.gravity / 8.0;
        3.0 * p0.cbrt() / self.g_contact
    }

    /// The 10×10 stiffness (or damping, with `(k2, k1) = (c_c, c_t)`) of the suspension, written
    /// entry by entry from the potential energy
    /// ½k_c Σ_b (u_tb − u_c − s_b θ_c)² + ½k_t Σ_{b,w} (u_w − u_tb − s_w θ_tb)²,
    /// s_1 = +l_c, s_2 = −l_c, s_w = +l_t (leading wheelset of a bogie), −l_t (trailing).
    /// Dofs (u_c, θ_c, u_t1, θ_t1, u_t2, θ_t2, u_w1, u_w2, u_w3, u_w4).
    pub fn suspension(&self, k2: f64, k1: f64) -> [[f64; 10]; 10] {
        let (lc, lt) = (self.lc, self.lt);
        let mut k = [[0.0; 10]; 10];
        k[0][0] = 2.0 * k2;
        k[1][1] = 2.0 * k2 * lc * lc;
        // body–bogie
        k[0][2] = -k2;
        k[0][4] = -k2;
        k[1][2] = -k2 * lc;
        k[1][4] = k2 * lc;
        // bogies
        for (ut, tt, w0) in [(2usize, 3usize, 6usize), (4, 5, 8)] {
            k[ut][ut] = k2 + 2.0 * k1;
            k[tt][tt] = 2.0 * k1 * lt * lt;
            k[ut][w0] = -k1;
            k[ut][w0 + 1] = -k1;
            k[tt][w0] = -k1 * lt;
            k[tt][w0 + 1] = k1 * lt;
            k[w0][w0] = k1;
            k[w0 + 1][w0 + 1] = k1;
        }
        for r in 0..10 {
            for c in 0..r {
                k[r][c] = k[c][r];
            }
        }
        k
    }

    pub fn mass(&self) -> [f64; 10] {
        let (mc, jc, mt, jt, mw) = (self.mc, self.jc, self.mt, self.jt, self.mw);
        [mc, jc, mt, jt, mt, jt, mw, mw, mw, mw]
    }

    /// Distances of wheelsets 1–4 behind wheelset 1 (eq. 8).
    pub fn distances(&self) -> [f64; 4] {
        [
            0.0,
            2.0 * self.lt,
            2.0 * self.lc,
            2.0 * self.lc + 2.0 * self.lt,
        ]
    }
}

/// Eq. 30 read as docs/conventions.md says, m²/(rad/m).
pub fn eq30(om: f64) -> f64 {
    if om <= 2.0 * PI {
        let (k, av, oc) = (0.25, 0.0339, 0.8245);
        k * av * oc * oc / (om * om * (om * om + oc * oc)) * 1e-4
    } else {
        0.036 * (om / (2.0 * PI)).powf(-3.15) * 1e-6 / (2.0 * PI)
    }
}

/// Hermite shape functions of a beam element of length `l` at `xi`.
pub fn hermite(xi: f64, l: f64) -> [f64; 4] {
    let s = xi / l;
    [
        1.0 - 3.0 * s * s + 2.0 * s * s * s,
        l * s * (1.0 - s) * (1.0 - s),
        s * s * (3.0 - 2.0 * s),
        l * s * s * (s - 1.0),
    ]
}
