//! Independent references for the tests: the paper's piecewise membership
//! functions written out as printed, and a 1-DOF pendulum plant.
#![allow(dead_code, unreachable_pub)]

/// Eq. (10)/(14): lower MF, odd k.
pub fn eq10_lower_odd(x: f64, c: f64, a: f64) -> f64 {
    if x < -c - a {
        1.0
    } else if x <= c - a {
        (c - a - x) / (2.0 * c)
    } else {
        0.0
    }
}

/// Eq. (11)/(15): lower MF, even k.
pub fn eq11_lower_even(x: f64, c: f64, a: f64) -> f64 {
    if x < -c + a {
        0.0
    } else if x <= c + a {
        (c - a + x) / (2.0 * c)
    } else {
        1.0
    }
}

/// Eq. (12)/(16): upper MF, odd k.
pub fn eq12_upper_odd(x: f64, c: f64, a: f64) -> f64 {
    if x < -c + a {
        1.0
    } else if x <= c + a {
        (c + a - x) / (2.0 * c)
    } else {
        0.0
    }
}

/// Eq. (13)/(17): upper MF, even k.
pub fn eq13_upper_even(x: f64, c: f64, a: f64) -> f64 {
    if x < -c - a {
        0.0
    } else if x <= c - a {
        (c + a + x) / (2.0 * c)
    } else {
        1.0
    }
}

/// Lower and upper memberships of MF index `k` (0-based) per the paper.
pub fn paper_mu(k: usize, x: f64, m: &it2fnn::TrapezoidIt2<f64>) -> (f64, f64) {
    if k % 2 == 0 {
        (
            eq10_lower_odd(x, m.c_lower, m.alpha_lower),
            eq12_upper_odd(x, m.c_upper, m.alpha_upper),
        )
    } else {
        (
            eq11_lower_even(x, m.c_lower, m.alpha_lower),
            eq13_upper_even(x, m.c_upper, m.alpha_upper),
        )
    }
}

/// A gravity-loaded arm: `m l² θ̈ = τ − m g l sin θ − b θ̇` (SI units).
#[derive(Clone, Copy, Debug)]
pub struct Pendulum {
    pub m: f64,
    pub l: f64,
    pub g: f64,
    pub b: f64,
    pub theta: f64,
    pub omega: f64,
}

impl Pendulum {
    pub fn new(theta: f64) -> Self {
        Self {
            m: 1.0,
            l: 0.3,
            g: 9.81,
            b: 0.1,
            theta,
            omega: 0.0,
        }
    }
    fn acc(&self, theta: f64, omega: f64, tau: f64) -> f64 {
        (tau - self.m * self.g * self.l * theta.sin() - self.b * omega) / (self.m * self.l * self.l)
    }
    /// RK4 over `dt` with the torque held (zero-order hold).
    pub fn step(&mut self, tau: f64, dt: f64) {
        let (t0, w0) = (self.theta, self.omega);
        let k1 = (w0, self.acc(t0, w0, tau));
        let k2 = (
            w0 + 0.5 * dt * k1.1,
            self.acc(t0 + 0.5 * dt * k1.0, w0 + 0.5 * dt * k1.1, tau),
        );
        let k3 = (
            w0 + 0.5 * dt * k2.1,
            self.acc(t0 + 0.5 * dt * k2.0, w0 + 0.5 * dt * k2.1, tau),
        );
        let k4 = (
            w0 + dt * k3.1,
            self.acc(t0 + dt * k3.0, w0 + dt * k3.1, tau),
        );
        self.theta = t0 + dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        self.omega = w0 + dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
}

/// The reference of the pendulum tests: `θ_d = 0.5 + 0.3 sin(π t)` rad.
pub fn reference(t: f64) -> (f64, f64) {
    let w = std::f64::consts::PI;
    (0.5 + 0.3 * (w * t).sin(), 0.3 * w * (w * t).cos())
}
