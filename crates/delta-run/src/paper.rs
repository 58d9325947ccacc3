//! The paper's published numbers (Lu, Zhao, Liu 2018, Tables 1 and 2),
//! kept apart from everything computed.

use delta_dyn::sim::Rmse;

/// Table 1 (sim 1), PD.
pub const PAPER_SIM1_PD: Rmse = Rmse {
    joint_rad: [0.0388, 0.0280, 0.0338],
    position_m: [9.9132e-4, 5.6100e-4, 9.5713e-3],
};
/// Table 1 (sim 1), SLIT2FNN.
pub const PAPER_SIM1_SLIT2FNN: Rmse = Rmse {
    joint_rad: [0.0077, 0.0064, 0.0086],
    position_m: [4.2494e-4, 3.8542e-4, 2.1068e-3],
};
/// Table 2 (sim 3), PD.
pub const PAPER_SIM3_PD: Rmse = Rmse {
    joint_rad: [0.0390, 0.0280, 0.0339],
    position_m: [1.1715e-3, 6.7610e-4, 9.5980e-3],
};
/// Table 2 (sim 3), SLIT2FNN.
pub const PAPER_SIM3_SLIT2FNN: Rmse = Rmse {
    joint_rad: [0.0084, 0.0068, 0.0088],
    position_m: [6.4289e-4, 4.6359e-4, 2.2643e-3],
};
/// The takeover time the paper reports ("about 1.7 s"), s.
pub const PAPER_TAKEOVER_S: f64 = 1.7;
