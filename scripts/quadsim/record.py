"""What a scenario run records from each FMU at every communication step: the variables of its
CSV time series, its metrics and its figures. The SSP package records the same ones.
"""

from __future__ import annotations

RECORD_PLANT = [
    "x_true",
    "y_true",
    "z_true",
    "vx",
    "vy",
    "vz",
    "d_x",
    "d_y",
    "d_z",
    "u1_actual",
    "u2_actual",
    "u3_actual",
    "u4_actual",
    "wind_x",
    "wind_y",
    "wind_z",
    "wind_acc_x",
    "wind_acc_y",
    "wind_acc_z",
    "payload_x",
    "payload_y",
    "payload_z",
    "cable_tension",
    "rotor_thrust_1",
    "rotor_thrust_2",
    "rotor_thrust_3",
    "rotor_thrust_4",
    "rotors_at_limit",
]
RECORD_CONTROLLER = [
    "x_d",
    "y_d",
    "z_d",
    "phi_d",
    "theta_d",
    "psi_d",
    "x_hat",
    "y_hat",
    "z_hat",
    "vx_hat",
    "vy_hat",
    "vz_hat",
    "d_hat_x",
    "d_hat_y",
    "d_hat_z",
    "g_hat_x",
    "g_hat_y",
    "g_hat_z",
    "weight_norm",
    "switching_gain_norm",
]
RECORD = {
    "plant": RECORD_PLANT + ["x", "y", "z", "phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot"],
    "controller": RECORD_CONTROLLER + ["u1", "u2", "u3", "u4"],
}
